#include "pipeline/render.h"

#include <filesystem>
#include <thread>
#include <vector>

#include "dltsync/io/atomic_file.h"
#include "dltsync/io/interrupt_cleanup.h"
#include "dltsync/io/json_file.h"
#include "dltsync/markers/tag_family.h"
#include "dltsync/synth/renderer.h"
#include "dltsync/video/video_writer.h"

namespace dltsync {
namespace {

namespace fs = std::filesystem;

nlohmann::json CameraTruth(const SynthScene& scene, int c, const Renderer& renderer, int frames) {
  const SynthCamera& cam = scene.cameras[c];
  const Dlt dlt = cam.TrueDlt();
  nlohmann::json j = {{"name", cam.name},
                      {"fps", cam.fps()},
                      {"fps_num", cam.fps_num},
                      {"fps_den", cam.fps_den},
                      {"offset_s", cam.offset_s},
                      {"rate", cam.rate()},
                      {"L", std::vector<double>(dlt.L.begin(), dlt.L.end())},
                      {"size", {cam.width, cam.height}},
                      {"k1", cam.k1},
                      {"k2", cam.k2},
                      {"scan", cam.scan == SynthCamera::Scan::kProgressive     ? "progressive"
                               : cam.scan == SynthCamera::Scan::kTopFieldFirst ? "tff"
                                                                               : "bff"},
                      {"exposure_s", cam.exposure_s},
                      {"line_time_s", cam.line_time_s}};
  nlohmann::json object_uv = nlohmann::json::object();
  for (const ObjectTag& t : scene.object) {
    Eigen::Vector2d uv;
    if (cam.Project(t.centre, &uv)) object_uv[t.name] = {uv.x(), uv.y()};
  }
  j["object_uv"] = object_uv;
  nlohmann::json samples = nlohmann::json::array();
  for (int k = 0; k < frames; ++k)
    for (const RenderSample& s : renderer.Samples(k)) {
      const Renderer::LandmarkTruth truth = renderer.Truth(s);
      nlohmann::json marks = nlohmann::json::object();
      for (int i = 0; i < kNumLandmarks; ++i) {
        const auto& p = truth.point_in_world[i];
        marks[LandmarkMarkerName(scene, i)] = {{"xyz", {p.x(), p.y(), p.z()}},
                                               {"uv", {truth.uv_px[i].x(), truth.uv_px[i].y()}},
                                               {"visible", truth.visible[i]}};
      }
      samples.push_back({{"index", s.index},
                         {"frame", s.frame},
                         {"field", s.field_parity},
                         {"time_s", s.time_s},
                         {"true_time_s", s.true_time_s},
                         {"landmarks", marks}});
    }
  j["samples"] = samples;
  return j;
}

}  // namespace

bool RenderScene(const std::string& scene_path, const RenderOptions& options, const RenderProgress& progress,
                 int* cameras, std::string* error) {
  nlohmann::json scene_json;
  SynthScene scene;
  if (!ReadJsonFile(scene_path, &scene_json, error)) return false;
  if (!SceneFromJson(scene_json, &scene, error)) {
    *error = scene_path + ": " + *error;
    return false;
  }
  if (!TagFamily(scene.family).ok()) {
    *error = scene_path + ": unknown tag family '" + scene.family + "'";
    return false;
  }
  const bool created = !fs::exists(options.out_dir);
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) {
    *error = options.out_dir + ": cannot create (" + ec.message() + ")";
    return false;
  }
  if (!options.force && fs::exists(fs::path(options.out_dir) / "truth.json")) {
    *error = options.out_dir + " already holds a rendering; use --force to replace it";
    return false;
  }
  std::vector<std::string> written;  // final names, renamed from temporaries at the end
  std::vector<std::string> temporaries;
  // Interrupted: the temporaries go, and what this rendering has put in place.
  InterruptGuard unfinished;
  if (created) unfinished.Add(options.out_dir, true);
  const auto fail = [&](const std::string& message) {
    *error = message;
    for (const auto& t : temporaries) fs::remove(t, ec);
    if (created) fs::remove_all(options.out_dir, ec);
    return false;
  };
  nlohmann::json truth = {{"scene", scene_path},
                          {"seed", scene.seed},
                          {"movement", ToString(scene.movement)},
                          {"family", scene.family},
                          {"body_tag_size_m", scene.body_tag_size_m},
                          {"landmark_names", nlohmann::json::object()},
                          {"cameras", nlohmann::json::array()}};
  for (int i = 0; i < kNumLandmarks; ++i) truth["landmark_names"][LandmarkMarkerName(scene, i)] = kLandmarkNames[i];
  for (size_t c = 0; c < scene.cameras.size(); ++c) {
    const SynthCamera& cam = scene.cameras[c];
    const Renderer renderer(scene, static_cast<int>(c));
    int frames = renderer.num_frames();
    if (options.max_frames > 0) frames = std::min(frames, options.max_frames);
    const std::string ext = cam.codec == SynthCamera::Codec::kH264 ? ".mp4" : ".mkv";
    const std::string final_path = (fs::path(options.out_dir) / ("cam" + std::to_string(c + 1) + ext)).string();
    const std::string temp_path =
        (fs::path(options.out_dir) / (".cam" + std::to_string(c + 1) + ".partial" + ext)).string();
    temporaries.push_back(temp_path);
    unfinished.Add(temp_path);
    VideoWriterOptions vo;
    vo.codec =
        cam.codec == SynthCamera::Codec::kH264 ? VideoWriterOptions::Codec::kH264 : VideoWriterOptions::Codec::kFfv1;
    vo.width = cam.width;
    vo.height = cam.height;
    vo.fps_num = cam.fps_num;
    vo.fps_den = cam.fps_den;
    vo.crf = cam.crf;
    vo.scan = cam.scan == SynthCamera::Scan::kProgressive     ? VideoWriterOptions::Scan::kProgressive
              : cam.scan == SynthCamera::Scan::kTopFieldFirst ? VideoWriterOptions::Scan::kTopFieldFirst
                                                              : VideoWriterOptions::Scan::kBottomFieldFirst;
    VideoWriter writer;
    if (!writer.Open(temp_path, vo, error)) return fail(*error);
    if (progress) progress(cam.name, 0, frames);
    // Frames are rendered two at a time on the two cores, written in order.
    const int batch = 2;
    std::vector<GrayImage> images(batch);
    for (int k0 = 0; k0 < frames; k0 += batch) {
      const int n = std::min(batch, frames - k0);
      std::vector<std::thread> workers;
      for (int b = 1; b < n; ++b) workers.emplace_back([&, b] { renderer.RenderFrame(k0 + b, &images[b]); });
      renderer.RenderFrame(k0, &images[0]);
      for (auto& w : workers) w.join();
      for (int b = 0; b < n; ++b)
        if (!writer.Write(images[b].view(), error)) return fail(*error);
      if (progress) progress(cam.name, k0 + n, frames);
    }
    if (!writer.Close(error)) return fail(*error);
    truth["cameras"].push_back(CameraTruth(scene, static_cast<int>(c), renderer, frames));
    written.push_back(final_path);
  }
  for (size_t i = 0; i < written.size(); ++i) {
    fs::rename(temporaries[i], written[i], ec);
    unfinished.Add(written[i]);
  }
  if (ec) return fail("cannot move the videos into place: " + ec.message());
  temporaries.clear();
  unfinished.Add((fs::path(options.out_dir) / "object.json").string());
  if (!WriteFileAtomically((fs::path(options.out_dir) / "object.json").string(), ObjectJson(scene).dump(1) + "\n",
                           error) ||
      !WriteFileAtomically((fs::path(options.out_dir) / "truth.json").string(), truth.dump() + "\n", error))
    return fail(*error);
  unfinished.Release();
  *cameras = static_cast<int>(scene.cameras.size());
  return true;
}

}  // namespace dltsync
