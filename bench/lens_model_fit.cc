// How well each DLT model can represent a rendered scene's lens, from exact
// images (no noise, no detection): for every camera of a scene JSON, the
// 11-, 12- and 16-parameter DLTs (dlt/calibrate.h) fitted to
//   - points whose images fill the frame (random pixels, at random depths
//     about the camera's look-at distance, back-projected through the lens):
//     the model's own error over the whole image, at held-out points; the
//     same over the frame's central half only;
//   - the calibration object's points in view, as a calibration from the
//     object would be: the error at held-out points whose images lie inside
//     the object points' image box, and in the frame's central half (where
//     the moving markers of the sample scenes are seen).
// What is left is the model's, not the calibration's noise: the renderer's
// lens (k1, k2, Brown's forward radial terms on the ideal normalised
// coordinates) is not a member of the DLT's distortion family (terms of the
// observed coordinates, dlt_types.h) beyond its first orders.
// Usage: lens_model_fit SCENE.json. Units: pixels.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "dltsync/dlt/calibrate.h"
#include "dltsync/synth/scene.h"

namespace dltsync {
namespace {

struct Box {
  double u0 = INFINITY, v0 = INFINITY, u1 = -INFINITY, v1 = -INFINITY;
  void Add(const Eigen::Vector2d& p) {
    u0 = std::min(u0, p.x()), v0 = std::min(v0, p.y()), u1 = std::max(u1, p.x()), v1 = std::max(v1, p.y());
  }
};

// Whether the camera sees x, and where (within the frame).
bool SeenInFrame(const SynthCamera& cam, const Eigen::Vector3d& x, Eigen::Vector2d* uv) {
  return cam.Project(x, uv) && uv->x() >= 0 && uv->y() >= 0 && uv->x() <= cam.width - 1 && uv->y() <= cam.height - 1;
}

// n points whose exact images are spread over the frame (or over `within`).
std::vector<ControlPointObservation> PointsFillingTheImage(const SynthCamera& cam, int n, const Box& within,
                                                           std::mt19937* random) {
  std::uniform_real_distribution<double> u(within.u0, within.u1), v(within.v0, within.v1), depth(0.6, 1.4);
  const double distance = (cam.look_at - cam.position).norm();
  const Eigen::Matrix3d world_from_cam = cam.CamFromWorldRotation().transpose();
  std::vector<ControlPointObservation> points;
  while (static_cast<int>(points.size()) < n) {
    const Eigen::Vector2d xy = cam.Undistort(Eigen::Vector2d(u(*random), v(*random)));
    const Eigen::Vector3d x = cam.position + world_from_cam * (distance * depth(*random) * xy.homogeneous());
    Eigen::Vector2d uv;
    if (SeenInFrame(cam, x, &uv)) points.push_back({"p", x, uv});
  }
  return points;
}

// Each model fitted to `fit`, and its error at every set of held_out.
void Report(const char* what, const std::vector<ControlPointObservation>& fit,
            const std::vector<std::pair<const char*, std::vector<ControlPointObservation>>>& held_out) {
  for (const int model : {11, 12, 16}) {
    CalibrateOptions options;
    options.parameters = model;
    const DltCalibration c = CalibrateDlt(fit, options);
    if (!c.ok()) {
      std::printf("  %s, DLT %d: %s\n", what, model, c.message.c_str());
      continue;
    }
    std::printf("  %s, DLT %d: fit RMS %.4f px over %zu points", what, model, c.rms_reprojection_px, fit.size());
    for (const auto& [where, points] : held_out) {
      double sum_sq = 0, largest = 0;
      for (const ControlPointObservation& p : points) {
        const double e = (c.dlt.Project(p.point_in_world) - p.uv_px).norm();
        sum_sq += e * e, largest = std::max(largest, e);
      }
      std::printf("; %s RMS %.4f px, max %.4f px", where, std::sqrt(sum_sq / points.size()), largest);
    }
    std::printf("\n");
  }
}

int Main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: lens_model_fit SCENE.json\n");
    return 2;
  }
  nlohmann::json json;
  std::ifstream in(argv[1]);
  SynthScene scene;
  std::string error;
  if (!in || !(in >> json) || !SceneFromJson(json, &scene, &error)) {
    std::fprintf(stderr, "%s: %s\n", argv[1], error.empty() ? "cannot read it" : error.c_str());
    return 1;
  }
  std::mt19937 random(1);
  for (const SynthCamera& cam : scene.cameras) {
    std::printf("%s: %dx%d, focal %.0f px, k1 %.3f, k2 %.3f\n", cam.name.c_str(), cam.width, cam.height, cam.focal_px,
                cam.k1, cam.k2);
    const Box frame{0, 0, cam.width - 1.0, cam.height - 1.0};
    const Box centre{cam.width / 4.0, cam.height / 4.0, cam.width * 0.75, cam.height * 0.75};
    Report("the whole frame", PointsFillingTheImage(cam, 2000, frame, &random),
           {{"held out", PointsFillingTheImage(cam, 2000, frame, &random)}});
    Report("the frame's central half", PointsFillingTheImage(cam, 2000, centre, &random),
           {{"held out", PointsFillingTheImage(cam, 2000, centre, &random)}});
    std::vector<ControlPointObservation> object;
    Box object_box;
    const nlohmann::json object_json = ObjectJson(scene);
    for (const auto& p : object_json["points"]) {
      const Eigen::Vector3d x(p["xyz"][0].get<double>(), p["xyz"][1].get<double>(), p["xyz"][2].get<double>());
      Eigen::Vector2d uv;
      if (!SeenInFrame(cam, x, &uv)) continue;
      object.push_back({p["name"].get<std::string>(), x, uv});
      object_box.Add(uv);
    }
    if (object.size() < 8) {
      std::printf("  the object: %zu points in view, too few\n", object.size());
      continue;
    }
    Report("the object's points", object,
           {{"held out in their box", PointsFillingTheImage(cam, 2000, object_box, &random)},
            {"in the frame's central half", PointsFillingTheImage(cam, 2000, centre, &random)}});
  }
  return 0;
}

}  // namespace
}  // namespace dltsync

int main(int argc, char** argv) { return dltsync::Main(argc, argv); }
