// dltsync detect MEDIA --out UV.csv
// Decodes MEDIA (anything FFmpeg reads, a still photo included), finds and
// tracks AprilTags, and writes the digitised CSV of interface.md with each
// frame's (or field's) true time and the extra columns id, decision_margin,
// hamming.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>

#include "dltsync/detect/tag_tracker.h"
#include "dltsync/io/atomic_file.h"
#include "dltsync/video/video_reader.h"
#include "pipeline/commands.h"
#include "pipeline/inputs.h"
#include "pipeline/stages.h"

namespace dltsync {
namespace {

struct DetectArgs {
  std::string media;
  std::string out_path;
  std::string family = "tag36h11";
  std::string fields = "auto";
  double fps = 0.0;
  int full_frame_interval = 10;
  bool no_tracking = false;
  float quad_decimate = 2.0f;
  bool refine_by_coverage = false;
  double min_margin = 15.0;
  std::string charuco;
  std::string aruco;
  std::string blobs;       // "", bright or dark
  std::string blob_names;  // marker set of first-frame positions
  double blob_min_contrast = 40.0;
  std::string overlay;
};

int RunDetect(const DetectArgs& args) {
  std::string error;
  TagTrackerOptions options;
  options.detector.family = args.family;
  options.detector.quad_decimate = args.quad_decimate;
  options.detector.min_decision_margin = args.min_margin;
  options.detector.refine_by_coverage = args.refine_by_coverage;
  options.full_frame_decimate = args.quad_decimate;
  options.full_frame_interval = args.full_frame_interval;
  options.tracking = !args.no_tracking;
  if (!options.detector.IsValid(&error)) {
    std::cerr << "dltsync detect: " << error << "\n";
    return 2;
  }
  VideoReaderOptions vo;
  vo.fps_override = args.fps;
  vo.fields = ParseFields(args.fields);
  const bool tty = isatty(STDERR_FILENO);
  DetectResult result;
  const auto progress = [&](int frames) {
    if (tty) std::fprintf(stderr, "\rdetect: frame %d", frames);
  };
  CharucoBoardSpec board;
  if (!args.charuco.empty() && !CharucoBoardSpec::Parse(args.charuco, &board, &error)) {
    std::cerr << "dltsync detect: --charuco " << error << "\n";
    return 2;
  }
  if (!args.aruco.empty()) board.dictionary = args.aruco;  // markers only
  if (!args.aruco.empty() && !CharucoDetector(board).ok()) {
    std::cerr << "dltsync detect: --aruco '" << args.aruco << "': not an OpenCV dictionary (DICT_4X4_50, ...)\n";
    return 2;
  }
  const bool use_aruco = !args.charuco.empty() || !args.aruco.empty();
  BlobTrackerOptions blob_options;
  if (!args.blobs.empty()) {
    if (use_aruco) {
      std::cerr << "dltsync detect: --blobs goes with neither --aruco nor --charuco\n";
      return 2;
    }
    if (!MakeBlobTrackerOptions(args.blobs == "bright", args.blob_min_contrast, args.blob_names, &blob_options,
                                &error)) {
      std::cerr << "dltsync detect: " << error << "\n";
      return 1;
    }
  } else if (!args.blob_names.empty()) {
    std::cerr << "dltsync detect: --blob-names needs --blobs bright|dark\n";
    return 2;
  }
  // The rows stream into the CSV's temporary as they are found (memory stays
  // flat over long videos); it replaces --out only once all went well.
  AtomicFileWriter out;
  if (!out.Open(args.out_path, &error) || !out.Write(DetectionsCsvHeader(), &error)) {
    std::cerr << "dltsync detect: " << error << "\n";
    return 1;
  }
  const DetectionStream stream = [&out](const DetectResult& r, size_t first, std::string* e) {
    return out.Write(FormatDetectionLines(r, first), e);
  };
  const bool ok = DetectVideo(args.media, vo, options, progress, &result, &error, use_aruco ? &board : nullptr,
                              args.overlay, stream, args.blobs.empty() ? nullptr : &blob_options);
  if (tty) std::fprintf(stderr, "\n");
  if (!ok) {
    std::cerr << "dltsync detect: " << error << "; nothing written\n";
    return 1;
  }
  for (const std::string& w : result.warnings) std::cerr << "warning: " << args.media << ": " << w << "\n";
  if (!out.Commit(&error)) {
    std::cerr << "dltsync detect: " << error << "\n";
    return 1;
  }
  const DecodeStats& s = result.stats;
  std::printf("%s: %d frames%s, %lld detections", args.media.c_str(), s.frames,
              s.interlaced ? " (split into fields)" : "", result.detections);
  if (!use_aruco && args.blobs.empty())
    std::printf(" (%d full-frame and %d region passes)", result.full_frame_passes, result.roi_passes);
  std::printf(" -> %s\n", args.out_path.c_str());
  return 0;
}

}  // namespace

CommandRunner AddDetectCommand(CLI::App* app) {
  auto args = std::make_shared<DetectArgs>();
  app->add_option("media", args->media, "video or photo (anything FFmpeg reads)")->required();
  app->add_option("--out", args->out_path, "digitised CSV to write")->required();
  app->add_option("--family", args->family, "AprilTag family")->default_val("tag36h11");
  AddTagCentresOption(app, &args->refine_by_coverage);
  app->add_option("--fields", args->fields, "split interlaced video into fields: auto (as flagged), off, tff, bff")
      ->check(CLI::IsMember({"auto", "off", "tff", "bff"}))
      ->default_val("auto");
  app->add_option("--fps", args->fps, "ignore the timestamps: time = frame / FPS (for broken containers)")
      ->check(CLI::PositiveNumber);
  app->add_option("--full-frame-every", args->full_frame_interval, "search the whole frame every N frames for new tags")
      ->check(CLI::Range(1, 10000))
      ->default_val(10);
  app->add_flag("--no-tracking", args->no_tracking, "search the whole frame every frame (slower)");
  app->add_option("--quad-decimate", args->quad_decimate, "decimation of the whole-frame search (1: full resolution)")
      ->check(CLI::Range(1.0, 8.0))
      ->default_val(2.0);
  app->add_option("--charuco", args->charuco,
                  "a ChArUco board instead of AprilTags: COLSxROWS:SQUARE_M:MARKER_M:DICT[:inverted]");
  app->add_option("--overlay", args->overlay, "also write an MP4 showing every detection and its track");
  app->add_option("--aruco", args->aruco, "ArUco markers of this OpenCV dictionary instead of AprilTags");
  app->add_option("--blobs", args->blobs,
                  "round blob markers instead of AprilTags: bright (retro-reflective) or dark (painted), followed "
                  "frame to frame and named blob1, blob2, ... or from --blob-names")
      ->check(CLI::IsMember({"bright", "dark"}));
  app->add_option("--blob-names", args->blob_names,
                  "marker set of the blobs' first-frame positions: {\"markers\": [{\"name\": \"l_wrist\", "
                  "\"uv\": [u, v]}, ...]}; blobs it does not name are not followed");
  app->add_option("--blob-min-contrast", args->blob_min_contrast, "grey levels a blob stands from its local background")
      ->check(CLI::PositiveNumber)
      ->default_val(40);
  app->add_option("--min-margin", args->min_margin, "drop detections with a decision margin below this")
      ->default_val(15.0);
  return [args] { return RunDetect(*args); };
}

}  // namespace dltsync
