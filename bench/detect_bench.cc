// Detection speed on a rendered 1080p sequence, as ratios measured in one run:
//   detect (tracker) wall time / decode-only wall time of the same file, and
//   full-frame detection every frame / tracker, at their recalls.
// Renders the sequence once (2 s at 50 fps, H.264) into a temporary file.
// Run: build/bench/detect_bench [frames]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "dltsync/detect/tag_tracker.h"
#include "dltsync/synth/renderer.h"
#include "dltsync/video/video_reader.h"
#include "dltsync/video/video_writer.h"

using namespace dltsync;

namespace {
double Seconds(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

long DetectAll(const std::string& path, const TagTrackerOptions& options, int* full_passes) {
  VideoReader reader;
  std::string error;
  if (!reader.Open(path, {}, &error)) std::abort();
  TagTracker tracker(options);
  DecodedFrame f;
  long n = 0;
  while (reader.Next(&f)) n += static_cast<long>(tracker.Process(f.gray, f.time_s).size());
  *full_passes = tracker.full_frame_passes();
  return n;
}
}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 100;
  nlohmann::json j = {{"seed", 7},
                      {"duration_s", frames / 50.0},
                      {"movement", "giant_circle"},
                      {"body_tag_size_m", 0.2},
                      {"object", {{"kind", "frame"}, {"tag_size_m", 0.22}}},
                      {"cameras",
                       {{{"size", {1920, 1080}},
                         {"focal_px", 1425},
                         {"position", {-2.0, -7.0, 2.0}},
                         {"look_at", {0.3, 0, 2.7}},
                         {"exposure_s", 0.002},
                         {"noise_sigma", 1.5},
                         {"crf", 20}}}}};
  SynthScene scene;
  std::string error;
  if (!SceneFromJson(j, &scene, &error)) return 1;
  const std::string path = (std::filesystem::temp_directory_path() / "dltsync_detect_bench.mp4").string();
  {
    Renderer renderer(scene, 0);
    VideoWriterOptions o;
    o.width = 1920;
    o.height = 1080;
    VideoWriter writer;
    if (!writer.Open(path, o, &error)) return 1;
    GrayImage image;
    const double t = Seconds([&] {
      for (int k = 0; k < frames; ++k) {
        renderer.RenderFrame(k, &image);
        writer.Write(image.view(), &error);
      }
    });
    writer.Close(&error);
    std::printf("rendered %d frames at 1080p in %.1f s (%.1f frames/s, one thread, encoding included)\n", frames, t,
                frames / t);
  }
  double decode_s = 1e30, tracked_s = 1e30, full_s = 1e30, full1_s = 1e30;
  long tracked_n = 0, full_n = 0, full1_n = 0;
  int tracked_passes = 0, full_passes = 0, full1_passes = 0;
  for (int rep = 0; rep < 3; ++rep) {
    decode_s = std::min(decode_s, Seconds([&] {
                          VideoReader reader;
                          reader.Open(path, {}, &error);
                          DecodedFrame f;
                          while (reader.Next(&f)) {
                          }
                        }));
    TagTrackerOptions tracked;
    tracked_s = std::min(tracked_s, Seconds([&] { tracked_n = DetectAll(path, tracked, &tracked_passes); }));
    TagTrackerOptions full;
    full.tracking = false;
    full_s = std::min(full_s, Seconds([&] { full_n = DetectAll(path, full, &full_passes); }));
    // Full frame at full resolution: the accuracy the tracker's regions have.
    TagTrackerOptions full1 = full;
    full1.detector.quad_decimate = 1.0f;
    full1_s = std::min(full1_s, Seconds([&] { full1_n = DetectAll(path, full1, &full1_passes); }));
  }
  std::printf("decode only: %.3f s (%.1f frames/s)\n", decode_s, frames / decode_s);
  std::printf("detect, tracker: %.3f s, %ld detections, %d full-frame passes\n", tracked_s, tracked_n, tracked_passes);
  std::printf("detect, full frame every frame: %.3f s, %ld detections\n", full_s, full_n);
  std::printf("detect, full frame at full resolution every frame: %.3f s, %ld detections\n", full1_s, full1_n);
  std::printf("ratio detect(tracker) / decode = %.2f\n", tracked_s / decode_s);
  std::printf(
      "ratio full-frame at full resolution / tracker = %.2f (detection only: %.2f); recall tracker / it = %.3f\n",
      full1_s / tracked_s, (full1_s - decode_s) / std::max(1e-9, tracked_s - decode_s),
      static_cast<double>(tracked_n) / std::max(1L, full1_n));
  std::printf("ratio full-frame / tracker = %.2f (detection only: %.2f); recall tracker / full = %.3f\n",
              full_s / tracked_s, (full_s - decode_s) / std::max(1e-9, tracked_s - decode_s),
              static_cast<double>(tracked_n) / std::max(1L, full_n));
  std::filesystem::remove(path);
  return 0;
}
