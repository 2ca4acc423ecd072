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
  DigitiseOptions digitise;  // the shared options (AddDigitiseOptions)
  std::string charuco;
  std::string aruco;
  std::string blobs;       // "", bright or dark
  std::string blob_names;  // first-frame positions (io/marker_positions.h)
  double blob_min_contrast = 40.0;
  std::string overlay;
};

// The DigitiseOptions that detect's arguments ask for; false on bad usage.
bool MakeOptions(const DetectArgs& args, DigitiseOptions* o, std::string* error) {
  *o = args.digitise;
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
  // Every detection is written; a marker seen twice in a frame is said once.
  RepeatedMarkers repeated;
  std::vector<std::string> markers;
  const DetectionSink sink = [&](const std::vector<DetectedRow>& rows, std::string* e) {
    markers.clear();
    for (const DetectedRow& d : rows) markers.push_back(d.row.marker);
    if (!rows.empty()) repeated.AddFrame(rows.front().row.frame, markers);
    return out.Write(FormatDetectedRows(rows), e);
  };
  DigitiseSummary summary;
  const bool ok = Digitise(args.media, options, sink, progress, &summary, &error);
  if (tty) std::fprintf(stderr, "\n");
  if (!ok) return Fail(cmd, error + "; nothing written", kExitFailed);
  for (const std::string& w : summary.warnings) std::cerr << "warning: " << args.media << ": " << w << "\n";
  for (const std::string& w : repeated.Lines()) std::cerr << "warning: " << args.media << ": " << w << "\n";
  if (!out.Commit(&error)) return Fail(cmd, error, kExitFailed);
  const DecodeStats& s = summary.stats;
  if (summary.fields)
    std::printf("%s: %d fields (%d frames split), %lld detections", args.media.c_str(), 2 * s.frames, s.frames,
                summary.detections);
  else
    std::printf("%s: %d frames%s, %lld detections", args.media.c_str(), s.frames,
                s.interlaced ? " (flagged interlaced, not split)" : "", summary.detections);
  if (!options.aruco && !options.blobs)
    std::printf(
        " (%d searches for new tags, covering %.0f%% of their frames, and %d region passes; %lld tracked tags "
        "re-measured without one; %lld found by looking back from a search; %lld left out, their plate behind "
        "another or past the image's edge)",
        summary.full_frame_passes, 100.0 * summary.searched_share, summary.roi_passes, summary.remeasured,
        summary.found_looking_back, summary.overlapping_left_out);
  if (options.FitsTagPatterns())
    std::printf("; %s (%s: they keep their corners)", PatternFitCount(summary, options.tags.detector.centres).c_str(),
                PatternFitRule(options.tags, summary.fields).c_str());
  std::printf(" -> %s\n", args.out_path.c_str());
  return kExitOk;
}

}  // namespace

CommandRunner AddDetectCommand(CLI::App* app) {
  auto args = std::make_shared<DetectArgs>();
  app->add_option("media", args->media, "video or photo (anything FFmpeg reads)")->required();
  app->add_option("--out", args->out_path, "digitised CSV to write")->required();
  AddDigitiseOptions(app, &args->digitise);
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
      ->check(kPositive)
      ->default_val(40);
  return [args] { return RunDetect(*args); };
}

}  // namespace dltsync
