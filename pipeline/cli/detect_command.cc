// dltsync detect MEDIA --out UV.csv
// Decodes MEDIA (anything FFmpeg reads, a still photo included), finds and
// tracks AprilTags, and writes the digitised CSV of interface.md with each
// frame's (or field's) true time and the extra columns id, decision_margin,
// hamming.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>

#include "dltsync/io/atomic_file.h"
#include "dltsync/io/uv_csv.h"
#include "pipeline/cli/commands.h"
#include "pipeline/cli/options.h"
#include "pipeline/digitise.h"

namespace dltsync {
namespace {

struct DetectArgs {
  std::string media;
  std::string out_path;
  std::string family = "tag36h11";
  VideoReaderOptions::Fields fields = VideoReaderOptions::Fields::kAuto;
  double fps = 0.0;
  int full_frame_interval = 10;
  bool no_tracking = false;
  float quad_decimate = 2.0f;
  bool refine_by_coverage = false;
  double min_margin = 15.0;
  std::string charuco;
  std::string aruco;
  std::string blobs;       // "", bright or dark
  std::string blob_names;  // first-frame positions (io/marker_positions.h)
  double blob_min_contrast = 40.0;
  std::string overlay;
};

// The DigitiseOptions that detect's arguments ask for; false on bad usage.
bool MakeOptions(const DetectArgs& args, DigitiseOptions* o, std::string* error) {
  o->tags.detector.family = args.family;
  o->tags.detector.quad_decimate = args.quad_decimate;
  o->tags.detector.min_decision_margin = args.min_margin;
  o->tags.detector.refine_by_coverage = args.refine_by_coverage;
  o->tags.full_frame_decimate = args.quad_decimate;
  o->tags.full_frame_interval = args.full_frame_interval;
  o->tags.tracking = !args.no_tracking;
  o->video.fps_override = args.fps;
  o->video.fields = args.fields;
  o->overlay_path = args.overlay;
  if (!args.charuco.empty()) {
    CharucoBoardSpec board;
    if (!CharucoBoardSpec::Parse(args.charuco, &board, error)) {
      *error = "--charuco " + *error;
      return false;
    }
    o->aruco = board;
  }
  if (!args.aruco.empty()) {
    o->aruco = o->aruco.value_or(CharucoBoardSpec{});
    o->aruco->dictionary = args.aruco;  // markers only
  }
  if (args.blobs.empty() && !args.blob_names.empty()) {
    *error = "--blob-names needs --blobs bright|dark";
    return false;
  }
  return o->IsValid(error);
}

int RunDetect(const DetectArgs& args) {
  const std::string cmd = "detect";
  std::string error;
  DigitiseOptions options;
  if (!MakeOptions(args, &options, &error)) return Fail(cmd, error, kExitUsage);
  if (!args.blobs.empty()) {
    BlobTrackerOptions blobs;
    if (options.aruco) return Fail(cmd, "--blobs goes with neither --aruco nor --charuco", kExitUsage);
    if (!MakeBlobTrackerOptions(args.blobs == "bright", args.blob_min_contrast, args.blob_names, &blobs, &error))
      return Fail(cmd, error, kExitFailed);
    options.blobs = blobs;
  }
  const bool tty = isatty(STDERR_FILENO);
  const auto progress = [&](int frames) {
    if (tty) std::fprintf(stderr, "\rdetect: frame %d", frames);
  };
  // The rows stream into the CSV's temporary as they are found (memory stays
  // flat over long videos); it replaces --out only once all went well.
  AtomicFileWriter out;
  if (!out.Open(args.out_path, &error) || !out.Write(DetectedRowsCsvHeader(), &error))
    return Fail(cmd, error, kExitFailed);
  const DetectionSink sink = [&out](const std::vector<DetectedRow>& rows, std::string* e) {
    return out.Write(FormatDetectedRows(rows), e);
  };
  DigitiseSummary summary;
  const bool ok = Digitise(args.media, options, sink, progress, &summary, &error);
  if (tty) std::fprintf(stderr, "\n");
  if (!ok) return Fail(cmd, error + "; nothing written", kExitFailed);
  for (const std::string& w : summary.warnings) std::cerr << "warning: " << args.media << ": " << w << "\n";
  if (!out.Commit(&error)) return Fail(cmd, error, kExitFailed);
  const DecodeStats& s = summary.stats;
  std::printf("%s: %d frames%s, %lld detections", args.media.c_str(), s.frames,
              s.interlaced ? " (split into fields)" : "", summary.detections);
  if (!options.aruco && !options.blobs)
    std::printf(" (%d full-frame and %d region passes)", summary.full_frame_passes, summary.roi_passes);
  std::printf(" -> %s\n", args.out_path.c_str());
  return kExitOk;
}

}  // namespace

CommandRunner AddDetectCommand(CLI::App* app) {
  auto args = std::make_shared<DetectArgs>();
  app->add_option("media", args->media, "video or photo (anything FFmpeg reads)")->required();
  app->add_option("--out", args->out_path, "digitised CSV to write")->required();
  app->add_option("--family", args->family, "AprilTag family")->default_val("tag36h11");
  AddTagCentresOption(app, &args->refine_by_coverage);
  AddFieldsOption(app, &args->fields);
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
                  "the blobs' first-frame positions: {\"markers\": [{\"name\": \"l_wrist\", "
                  "\"uv\": [u, v]}, ...]}; blobs it does not name are not followed");
  app->add_option("--blob-min-contrast", args->blob_min_contrast, "grey levels a blob stands from its local background")
      ->check(CLI::PositiveNumber)
      ->default_val(40);
  app->add_option("--min-margin", args->min_margin, "drop detections with a decision margin below this")
      ->default_val(15.0);
  return [args] { return RunDetect(*args); };
}

}  // namespace dltsync
