#include "pipeline/calibrate.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include "dltsync/dlt/camera_geometry.h"

namespace dltsync {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct MedianPosition {
  Eigen::Vector2d uv_px;
  int frames = 0;  // in which it was seen
};

// Each control point's median image position in camera c over the frames
// asked for. The object's tracks are loaded a few at a time, at most about
// kMaxSamplesLoaded samples at once.
bool MedianPositions(const CalibrationObject& object, const CameraSource& cameras, size_t c,
                     const CameraCalibrationOptions& options, std::map<std::string, MedianPosition>* medians,
                     std::string* error) {
  constexpr size_t kMaxSamplesLoaded = 1 << 20;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const CameraData& cam = cameras.Extent(c);
  const double frames = std::max(1.0, (cam.last_time_s - cam.first_time_s) / std::max(cam.frame_period_s, 1e-9));
  const size_t per_load = std::max<size_t>(1, static_cast<size_t>(kMaxSamplesLoaded / frames));
  std::set<std::string> group;
  const auto measure = [&]() {
    std::shared_ptr<const CameraData> data;
    if (!cameras.Load(c, {{-kInf, kInf}}, &group, &data, error)) return false;
    for (const Track& t : data->tracks) {
      std::vector<double> u, v;
      for (const auto& s : t.samples)
        if (s.frame >= options.first_frame && s.frame <= options.last_frame) u.push_back(s.u_px), v.push_back(s.v_px);
      if (!u.empty()) (*medians)[t.marker] = {{Median(u), Median(v)}, static_cast<int>(u.size())};
    }
    group.clear();
    return true;
  };
  for (const auto& p : object.points) {
    if (cam.Find(p.name) == nullptr) continue;
    group.insert(p.name);
    if (group.size() >= per_load && !measure()) return false;
  }
  return group.empty() || measure();
}

const DltModelAssessment* ModelWith(const std::vector<DltModelAssessment>& models, int parameters) {
  for (const DltModelAssessment& m : models)
    if (m.parameters == parameters) return &m;
  return nullptr;
}

// Leaves out of *medians the points seen in fewer than half as many frames
// as the camera's best-seen point (calibrate.h says why), as
// long as kMinControlPointsKept remain; says which in *warnings.
void LeaveOutIntermittentPoints(const std::string& camera, std::map<std::string, MedianPosition>* medians,
                                std::vector<std::string>* warnings) {
  int best = 0;
  for (const auto& [name, m] : *medians) best = std::max(best, m.frames);
  std::vector<std::string> intermittent;
  for (const auto& [name, m] : *medians)
    if (2 * m.frames < best) intermittent.push_back(name + " (" + std::to_string(m.frames) + ")");
  if (intermittent.empty()) return;
  std::string list;
  for (const std::string& i : intermittent) list += (list.empty() ? "" : ", ") + i;
  const std::string seen = " (frames seen in): each is seen in under half of the " + std::to_string(best) +
                           " frames of the camera's best-seen point, so it is hidden in most and may be cut where "
                           "seen";
  if (medians->size() - intermittent.size() < kMinControlPointsKept) {
    warnings->push_back(camera + ": kept, as fewer than " + std::to_string(kMinControlPointsKept) +
                        " would remain, the control points " + list + seen);
    return;
  }
  for (auto it = medians->begin(); it != medians->end();)
    it = 2 * it->second.frames < best ? medians->erase(it) : std::next(it);
  warnings->push_back(camera + ": left out of the calibration, the control points " + list + seen);
}

}  // namespace

bool CameraCalibrationOptions::IsValid(std::string* error) const {
  if (first_frame < 0 || first_frame > last_frame) {
    *error = "calibration frames " + std::to_string(first_frame) + ":" + std::to_string(last_frame) +
             ": expected A:B with 0 <= A <= B";
    return false;
  }
  if (parameters != 0 && parameters != 11 && parameters != 12 && parameters != 16) {
    *error = "DLT model " + std::to_string(parameters) + ": expected 11, 12, 16 or auto";
    return false;
  }
  return true;
}

int ObjectPointsSeen(const CalibrationObject& object, const CameraData& camera) {
  int seen = 0;
  for (const auto& p : object.points) seen += camera.Find(p.name) != nullptr;
  return seen;
}

namespace {

std::string FormatPx(double px) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f px", px);
  return text;
}

// A calibration that cannot be right fails, naming the camera; one that
// leaves far more error than detections have is warned about.
bool CheckCalibrations(const CameraSource& cameras, CalibrationResult* result, std::string* error) {
  std::vector<std::string> names;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  int points = 0;
  for (size_t c = 0; c < result->dlts.size(); ++c) {
    names.push_back(cameras.Extent(c).name);
    const DltCalibration& k = result->per_camera[c];
    const std::string rms = FormatPx(k.rms_reprojection_px);
    const std::string over = " over its " + std::to_string(result->observations[c].size()) + " control points";
    if (k.rms_reprojection_px > kMaxCalibrationRmsPx) {
      *error = names[c] + ": its DLT leaves " + rms + " RMS of reprojection error" + over +
               ", where detections are good to a pixel: the points it sees do not fit one camera (a video of "
               "another scene, or an object file whose names are on other points?)";
      return false;
    }
    if (k.rms_reprojection_px > kWarnCalibrationRmsPx) {
      const int recommended = result->recommended[c];
      result->warnings.push_back(
          names[c] + ": the " + std::to_string(k.dlt.parameter_count()) + "-parameter DLT leaves " + rms +
          " RMS of reprojection error" + over + ", far more than detections have" +
          (recommended != 0 && recommended != k.dlt.parameter_count()
               ? "; the held-out errors recommend " + std::to_string(recommended) + " parameters (--model auto)"
               : "; check the object's coordinates and the points' names"));
    }
    for (const ControlPointObservation& o : result->observations[c]) centroid += o.point_in_world, ++points;
  }
  return CheckTriangulation(result->dlts, names, Eigen::Vector3d(centroid / std::max(points, 1)), error);
}

}  // namespace

bool CalibrateCameras(const CalibrationObject& object, const CameraSource& cameras,
                      const CameraCalibrationOptions& options, CalibrationResult* result, std::string* error) {
  *result = CalibrationResult{};
  if (!options.IsValid(error)) return false;
  for (size_t c = 0; c < cameras.size(); ++c) {
    const std::string& name = cameras.Extent(c).name;
    std::map<std::string, MedianPosition> medians;
    if (!MedianPositions(object, cameras, c, options, &medians, error)) return false;
    LeaveOutIntermittentPoints(name, &medians, &result->warnings);
    std::vector<ControlPointObservation> points;
    for (const auto& p : object.points) {
      const auto m = medians.find(p.name);
      if (m != medians.end()) points.push_back({p.name, p.xyz, m->second.uv_px});
    }
    if (points.empty()) {
      const std::string which =
          std::to_string(object.points.size()) + " points (" + object.points.front().name + ", ...)";
      *error = ObjectPointsSeen(object, cameras.Extent(c)) == 0
                   ? name + ": none of the object's " + which +
                         " is among this camera's markers; check the object file's names and the markers "
                         "digitised (--family, --blob-names)"
                   : name + ": none of the object's " + which + " is seen in the calibration frames " +
                         std::to_string(options.first_frame) + ":" + std::to_string(options.last_frame);
      return false;
    }
    std::vector<DltModelAssessment> models = AssessDltModels(points);
    const int recommended = RecommendDltModel(models);
    const int used = options.parameters != 0 ? options.parameters : (recommended != 0 ? recommended : 11);
    const DltModelAssessment* model = ModelWith(models, used);
    if (model == nullptr || !model->calibration.ok()) {
      *error = name + ": " + (model ? model->calibration.message : "no " + std::to_string(used) + "-parameter DLT") +
               " (" + std::to_string(points.size()) + " of the object's " + std::to_string(object.points.size()) +
               " points were seen)";
      return false;
    }
    result->dlts.push_back(model->calibration.dlt);
    result->per_camera.push_back(model->calibration);
    result->models.push_back(std::move(models));
    result->recommended.push_back(recommended);
    result->observations.push_back(std::move(points));
  }
  if (!CheckCalibrations(cameras, result, error)) return false;
  if (result->dlts.size() >= 2) result->dlt_error = ComputeDltError(result->dlts, result->observations);
  return true;
}

}  // namespace dltsync
