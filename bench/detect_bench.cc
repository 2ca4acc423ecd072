// Detection speed on a rendered sequence, as ratios measured in one run
// (each time the best of 3):
//   end to end: decoding and tracking (what `dltsync detect` does) / decoding
//   alone, the same file;
//   detection alone, on the frames decoded into memory beforehand: full-frame
//   detection every frame (libapriltag at decimation 2, its default, and at
//   full resolution) / the tracker, with their recalls (detections / the
//   full-resolution pass's); the tracker re-measuring tracked tags
//   (detect/tag_remeasure.h) and searching every tracked tag's region;
//   centre accuracy: the body tags' centres against the renderer's truth,
//   over the detections all three of the trackers and the full-resolution
//   pass share.
// With --centres, only the tracker on the frames in memory, with each way
// of placing a tag's centre (--tag-centres homography, model and auto):
// its time a frame / homography's, the pattern fits, and the body tags'
// centre errors over the detections all three share.
// Renders the sequence once (50 fps, H.264) into a temporary file: the
// project's benchmark scene (a textured background, 0.2 m body tags, sensor
// noise 1.5, CRF 20, 2 ms exposure), or with --scene cluttered one that looks
// like a gym (sample_videos/cluttered_circles.json: a cluttered background,
// 0.14 m body tags, noise 2.0, CRF 23, 4 ms exposure); 1080p, or 720p with
// --height 720.
// Run: build/bench/detect_bench [frames, default 250] [--full-frame-decimate D]
//        [--full-frame-every N] [--search-min-white-black-diff G]
//        [--search-min-change-grey C (0: the whole frame at every search)]
//        [--scene textured|cluttered] [--height 1080|720] [--centres]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "dltsync/detect/tag_tracker.h"
#include "dltsync/synth/renderer.h"
#include "dltsync/video/decode_ahead.h"
#include "dltsync/video/video_reader.h"
#include "dltsync/video/video_writer.h"

using namespace dltsync;

namespace {
double Seconds(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct DecodedFrames {
  std::vector<GrayImage> images;
  std::vector<double> times_s;
};

// Centre errors against the renderer's truth, by (frame, id): the body
// tags' (the object's tags have no truth per frame).
using CentreErrors = std::map<std::pair<int, int>, double>;

struct DetectedFrames {
  long detections = 0;
  CentreErrors errors;
};

// Detections in frames already decoded, one tracker over all of them.
// With fits and carried: the tracker's pattern fits and carried shifts.
DetectedFrames DetectDecoded(const DecodedFrames& frames, const TagTrackerOptions& options, const Renderer& truth,
                             int body_first_id, long long* fits = nullptr, long long* carried = nullptr) {
  TagTracker tracker(options);
  DetectedFrames out;
  const auto count = [&](const std::vector<TrackedFrame>& done) {
    for (const TrackedFrame& t : done) {
      out.detections += static_cast<long>(t.detections.size());
      const Renderer::LandmarkTruth at = truth.Truth(truth.Samples(t.serial)[0]);
      for (const TagDetection& d : t.detections) {
        const int landmark = d.id - body_first_id;
        if (landmark >= 0 && landmark < kNumLandmarks && at.visible[landmark])
          out.errors[{t.serial, d.id}] = (d.centre_px - at.uv_px[landmark]).norm();
      }
    }
  };
  for (size_t k = 0; k < frames.images.size(); ++k) count(tracker.Process(frames.images[k].view(), frames.times_s[k]));
  count(tracker.Finish());
  if (fits) *fits = tracker.model_fits();
  if (carried) *carried = tracker.model_shifts_carried();
  return out;
}

// RMS and 95th percentile of the errors at the (frame, id)s that `common`
// also has, px.
void PrintAccuracy(const char* name, const CentreErrors& errors, const CentreErrors& common) {
  std::vector<double> e;
  for (const auto& [key, error] : errors)
    if (common.count(key)) e.push_back(error);
  if (e.empty()) return;
  double sum_sq = 0;
  for (const double x : e) sum_sq += x * x;
  std::sort(e.begin(), e.end());
  std::printf(
      "  %s: centre error against the truth over %zu body-tag detections it shares with the others: RMS %.4f px, "
      "95th percentile %.4f px\n",
      name, e.size(), std::sqrt(sum_sq / static_cast<double>(e.size())), e[e.size() * 95 / 100]);
}

CentreErrors Shared(const std::vector<const CentreErrors*>& all) {
  CentreErrors shared = *all.front();
  for (const CentreErrors* e : all)
    for (auto it = shared.begin(); it != shared.end();) it = e->count(it->first) ? std::next(it) : shared.erase(it);
  return shared;
}

// *searched_share: of the searches' frames, the share they covered.
long DetectAll(const std::string& path, const TagTrackerOptions& options, int* full_passes, double* searched_share) {
  VideoReader reader;
  std::string error;
  if (!reader.Open(path, {}, &error)) std::abort();
  TagTracker tracker(options);
  DecodeAhead ahead(&reader, options.FramesToDecodeAhead());  // as `dltsync detect` reads
  DecodedFrame f;
  long n = 0;
  const auto count = [&n](const std::vector<TrackedFrame>& done) {
    for (const TrackedFrame& t : done) n += static_cast<long>(t.detections.size());
  };
  while (ahead.Next(&f)) count(tracker.Process(f.gray, f.time_s));
  count(tracker.Finish());
  *full_passes = tracker.full_frame_passes();
  *searched_share = tracker.searched_share();
  return n;
}
// The benchmark scene (header), or false for an unknown one.
bool BenchScene(int frames, const std::string& background, int height, SynthScene* scene) {
  if ((background != "textured" && background != "cluttered") || (height != 1080 && height != 720)) return false;
  const bool gym = background == "cluttered";
  const nlohmann::json j = {{"seed", 7},
                            {"duration_s", frames / 50.0},
                            {"movement", "giant_circle"},
                            {"background", background},
                            {"body_tag_size_m", gym ? 0.14 : 0.2},
                            {"object", {{"kind", "frame"}, {"tag_size_m", 0.22}}},
                            {"cameras",
                             {{{"size", {height * 16 / 9, height}},
                               {"focal_px", 1425.0 * height / 1080},
                               {"position", {-2.0, -7.0, 2.0}},
                               {"look_at", {0.3, 0, 2.7}},
                               {"exposure_s", gym ? 0.004 : 0.002},
                               {"noise_sigma", gym ? 2.0 : 1.5},
                               {"crf", gym ? 23 : 20}}}}};
  std::string error;
  return SceneFromJson(j, scene, &error);
}

bool RenderToFile(const SynthScene& scene, int frames, const std::string& path) {
  Renderer renderer(scene, 0);
  VideoWriterOptions o;
  o.width = scene.cameras[0].width;
  o.height = scene.cameras[0].height;
  VideoWriter writer;
  std::string error;
  if (!writer.Open(path, o, &error)) return false;
  GrayImage image;
  const double t = Seconds([&] {
    for (int k = 0; k < frames; ++k) {
      renderer.RenderFrame(k, &image);
      writer.Write(image.view(), &error);
    }
  });
  std::printf("rendered %d frames at %dp in %.1f s (%.1f frames/s, one thread, encoding included)\n", frames, o.height,
              t, frames / t);
  return writer.Close(&error);
}

// Decoding alone against decoding and tracking, the same file.
void TimeEndToEnd(const std::string& path, const TagTrackerOptions& tracked, int frames) {
  double decode_s = 1e30, detect_s = 1e30;
  long detect_n = 0;
  int detect_passes = 0;
  double searched_share = 0.0;
  for (int rep = 0; rep < 3; ++rep) {
    decode_s = std::min(decode_s, Seconds([&] {
                          VideoReader reader;
                          std::string error;
                          reader.Open(path, {}, &error);
                          DecodedFrame f;
                          while (reader.Next(&f)) {
                          }
                        }));
    detect_s =
        std::min(detect_s, Seconds([&] { detect_n = DetectAll(path, tracked, &detect_passes, &searched_share); }));
  }
  std::printf("end to end, %d frames:\n", frames);
  std::printf("  decode only: %.3f s (%.1f frames/s)\n", decode_s, frames / decode_s);
  std::printf("  decode + tracker: %.3f s, %ld detections, %d searches for new tags covering %.3f of their frames\n",
              detect_s, detect_n, detect_passes, searched_share);
  std::printf("  ratio detect / decode = %.2f\n", detect_s / decode_s);
}

DecodedFrames DecodeIntoMemory(const std::string& path) {
  DecodedFrames decoded;
  VideoReader reader;
  std::string error;
  reader.Open(path, {}, &error);
  DecodedFrame f;
  while (reader.Next(&f)) {
    decoded.images.emplace_back().Assign(f.gray.view);
    decoded.times_s.push_back(f.time_s);
  }
  return decoded;
}

// The trackers and the full-frame passes on frames in memory: times,
// recalls and centre errors (header).
void TimeDetectionAlone(const DecodedFrames& decoded, const TagTrackerOptions& tracked, const SynthScene& scene) {
  TagTrackerOptions by_regions = tracked;
  by_regions.remeasure_tracked = false;
  TagTrackerOptions full2;
  full2.tracking = false;
  TagTrackerOptions full1 = full2;
  full1.detector.quad_decimate = 1.0f;
  const Renderer truth(scene, 0);
  double tracked_s = 1e30, regions_s = 1e30, full2_s = 1e30, full1_s = 1e30;
  DetectedFrames tracked_d, regions_d, full2_d, full1_d;
  const auto time = [&](const TagTrackerOptions& o, double* best_s, DetectedFrames* d) {
    *best_s = std::min(*best_s, Seconds([&] { *d = DetectDecoded(decoded, o, truth, scene.body_first_id); }));
  };
  for (int rep = 0; rep < 3; ++rep) {
    time(tracked, &tracked_s, &tracked_d);
    time(by_regions, &regions_s, &regions_d);
    time(full2, &full2_s, &full2_d);
    time(full1, &full1_s, &full1_d);
  }
  const double n = static_cast<double>(decoded.images.size());
  const auto recall = [&](const DetectedFrames& d) {
    return static_cast<double>(d.detections) / static_cast<double>(full1_d.detections);
  };
  std::printf(
      "detection alone, frames in memory (ms per frame, detections, recall against full frame at full "
      "resolution):\n");
  std::printf(
      "  tracker, tracked tags re-measured (full-frame search every %d frames at decimation up to %.0f): %.2f ms, "
      "%ld, %.4f\n",
      tracked.full_frame_interval, tracked.full_frame_decimate, 1e3 * tracked_s / n, tracked_d.detections,
      recall(tracked_d));
  std::printf("  tracker, every tracked tag's region searched: %.2f ms, %ld, %.4f\n", 1e3 * regions_s / n,
              regions_d.detections, recall(regions_d));
  std::printf("  full frame at decimation 2 every frame: %.2f ms, %ld, %.4f\n", 1e3 * full2_s / n, full2_d.detections,
              recall(full2_d));
  std::printf("  full frame at full resolution every frame: %.2f ms, %ld\n", 1e3 * full1_s / n, full1_d.detections);
  std::printf("  ratio tracker by regions / tracker re-measuring = %.2f\n", regions_s / tracked_s);
  std::printf("  ratio full frame at decimation 2 / tracker = %.2f\n", full2_s / tracked_s);
  std::printf("  ratio full frame at full resolution / tracker = %.2f\n", full1_s / tracked_s);
  const CentreErrors shared = Shared({&tracked_d.errors, &regions_d.errors, &full1_d.errors});
  PrintAccuracy("tracker, re-measured", tracked_d.errors, shared);
  PrintAccuracy("tracker, by regions", regions_d.errors, shared);
  PrintAccuracy("full frame at full resolution", full1_d.errors, shared);
}

// The tracker with each way of placing the centres (header, --centres).
void TimeCentres(const DecodedFrames& decoded, const TagTrackerOptions& tracked, const SynthScene& scene) {
  const Renderer truth(scene, 0);
  struct Way {
    Way(const char* n, TagCentres c) : name(n), centres(c) {}
    const char* name;
    TagCentres centres;
    double best_s = 1e30;
    long long fits = 0, carried = 0;
    DetectedFrames found;
  };
  std::vector<Way> ways = {
      {"homography", TagCentres::kHomography}, {"model", TagCentres::kModel}, {"auto", TagCentres::kModelWhereMoving}};
  for (int rep = 0; rep < 3; ++rep)
    for (Way& w : ways) {
      TagTrackerOptions o = tracked;
      o.detector.centres = w.centres;
      w.best_s = std::min(w.best_s, Seconds([&] {
                            w.found = DetectDecoded(decoded, o, truth, scene.body_first_id, &w.fits, &w.carried);
                          }));
    }
  const double n = static_cast<double>(decoded.images.size());
  std::printf("tracker alone, frames in memory, by --tag-centres (best of 3):\n");
  for (const Way& w : ways)
    std::printf("  %s: %.2f ms a frame, %.2f x homography's, %lld pattern fits, %lld carried, %ld detections\n", w.name,
                1e3 * w.best_s / n, w.best_s / ways[0].best_s, w.fits, w.carried, w.found.detections);
  const CentreErrors shared = Shared({&ways[0].found.errors, &ways[1].found.errors, &ways[2].found.errors});
  for (const Way& w : ways) PrintAccuracy(w.name, w.found.errors, shared);
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 250, height = 1080;
  float full_frame_decimate = 2.0f;
  int full_frame_every = TagTrackerOptions().full_frame_interval;
  int search_flat = TagTrackerOptions().search_min_white_black_diff;
  double search_change = TagTrackerOptions().search_min_change_grey;
  std::string background = "textured";
  bool centres_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--full-frame-decimate" && i + 1 < argc)
      full_frame_decimate = static_cast<float>(std::atof(argv[++i]));
    else if (arg == "--full-frame-every" && i + 1 < argc)
      full_frame_every = std::atoi(argv[++i]);
    else if (arg == "--search-min-white-black-diff" && i + 1 < argc)
      search_flat = std::atoi(argv[++i]);
    else if (arg == "--search-min-change-grey" && i + 1 < argc)
      search_change = std::atof(argv[++i]);
    else if (arg == "--scene" && i + 1 < argc)
      background = argv[++i];
    else if (arg == "--height" && i + 1 < argc)
      height = std::atoi(argv[++i]);
    else if (arg == "--centres")
      centres_only = true;
    else
      frames = std::atoi(argv[i]);
  }
  SynthScene scene;
  if (!BenchScene(frames, background, height, &scene)) {
    std::fprintf(stderr, "--scene textured|cluttered, --height 1080|720\n");
    return 2;
  }
  const std::string path = (std::filesystem::temp_directory_path() / "dltsync_detect_bench.mp4").string();
  std::printf("the %s scene:\n", background.c_str());
  if (!RenderToFile(scene, frames, path)) return 1;
  TagTrackerOptions tracked;
  tracked.detector.threads = 1;  // as Digitise makes it: the decoding thread takes the other core
  tracked.full_frame_decimate = full_frame_decimate;
  tracked.full_frame_interval = full_frame_every;
  tracked.search_min_white_black_diff = search_flat;
  tracked.search_min_change_grey = search_change;
  if (centres_only) {
    TimeCentres(DecodeIntoMemory(path), tracked, scene);
  } else {
    TimeEndToEnd(path, tracked, frames);
    TimeDetectionAlone(DecodeIntoMemory(path), tracked, scene);
  }
  std::filesystem::remove(path);
  return 0;
}
