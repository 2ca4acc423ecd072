// dltsync detect MEDIA --out UV.csv
// Decodes MEDIA (anything FFmpeg reads, a still photo included), finds and
// tracks AprilTags, and writes the digitised CSV of interface.md with each
// frame's (or field's) true time and the extra columns id, decision_margin,
// hamming.
#include <cstdio>
#include <iostream>
#include <memory>
#include <unistd.h>

#include "dltsync/detect/tag_tracker.h"
#include "dltsync/io/atomic_file.h"
#include "dltsync/video/video_reader.h"
#include "pipeline/commands.h"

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
  double min_margin = 15.0;
};

int RunDetect(const DetectArgs& args) {
  std::string error;
  TagTrackerOptions options;
  options.detector.family = args.family;
  options.detector.quad_decimate = args.quad_decimate;
  options.detector.min_decision_margin = args.min_margin;
  options.full_frame_decimate = args.quad_decimate;
  options.full_frame_interval = args.full_frame_interval;
  options.tracking = !args.no_tracking;
  if (!options.detector.IsValid(&error)) {
    std::cerr << "dltsync detect: " << error << "\n";
    return 2;
  }
  VideoReaderOptions vo;
  vo.fps_override = args.fps;
  vo.fields = args.fields == "off"   ? VideoReaderOptions::Fields::kOff
              : args.fields == "tff" ? VideoReaderOptions::Fields::kTopFirst
              : args.fields == "bff" ? VideoReaderOptions::Fields::kBottomFirst
                                     : VideoReaderOptions::Fields::kAuto;
  VideoReader reader;
  if (!reader.Open(args.media, vo, &error)) {
    std::cerr << "dltsync detect: " << error << "\n";
    return 1;
  }
  TagTracker tracker(options);
  const bool tty = isatty(STDERR_FILENO);
  std::string csv = "frame,time_s,marker,u,v,id,decision_margin,hamming\n";
  char line[256];
  DecodedFrame frame;
  long detections = 0;
  const long long expected = reader.stats().container_frames;
  while (reader.Next(&frame)) {
    for (const TagDetection& d : tracker.Process(frame.gray, frame.time_s)) {
      // Field rows back to full-frame rows: field row j is frame row 2 j + parity.
      const double v = frame.field_parity < 0 ? d.centre_px.y() : 2.0 * d.centre_px.y() + frame.field_parity;
      std::snprintf(line, sizeof line, "%d,%.9f,tag%d,%.4f,%.4f,%d,%.2f,%d\n", frame.index, frame.time_s, d.id,
                    d.centre_px.x(), v, d.id, d.decision_margin, d.hamming);
      csv += line;
      ++detections;
    }
    if (tty && frame.index % 10 == 0)
      std::fprintf(stderr, "\rdetect: frame %d%s%lld, %ld detections", frame.index + 1, expected ? "/" : "",
                   expected, detections);
  }
  if (tty) std::fprintf(stderr, "\n");
  const DecodeStats& s = reader.stats();
  if (!reader.error().empty() || s.truncated) {
    std::cerr << "dltsync detect: " << args.media << ": the video is damaged or truncated: decoded " << s.frames
              << " frames" << (reader.error().empty() ? "" : " (" + reader.error() + ")") << "; nothing written\n";
    return 1;
  }
  if (s.frames == 0) {
    std::cerr << "dltsync detect: " << args.media << ": no frame could be decoded\n";
    return 1;
  }
  if (detections == 0) {
    std::cerr << "dltsync detect: " << args.media << ": no " << args.family << " marker found in " << s.frames
              << " frames; nothing written\n";
    return 1;
  }
  // What users trip over, said before it bites.
  if (s.repeated_timestamps) std::cerr << "warning: " << s.repeated_timestamps << " frames repeat the previous timestamp\n";
  if (s.timestamp_gaps) std::cerr << "warning: " << s.timestamp_gaps << " timestamp gaps longer than 1.5 frames (dropped frames?)\n";
  if (s.variable_frame_rate)
    std::cerr << "warning: variable frame rate: steps from " << s.min_step_s * 1e3 << " to " << s.max_step_s * 1e3
              << " ms; the CSV keeps the true times\n";
  if (s.container_frames > 0 && s.container_frames != s.frames)
    std::cerr << "warning: the container claims " << s.container_frames << " frames, " << s.frames << " were decoded\n";
  if (s.rotation_deg != 0.0)
    std::cerr << "warning: rotation metadata of " << s.rotation_deg << " degrees: coordinates are of the stored (unrotated) frames\n";
  if (!WriteFileAtomically(args.out_path, csv, &error)) {
    std::cerr << "dltsync detect: " << error << "\n";
    return 1;
  }
  std::printf("%s: %d frames%s, %ld detections (%d full-frame and %d region passes) -> %s\n", args.media.c_str(),
              s.frames, s.interlaced ? " (split into fields)" : "", detections, tracker.full_frame_passes(),
              tracker.roi_passes(), args.out_path.c_str());
  return 0;
}

}  // namespace

CommandRunner AddDetectCommand(CLI::App* app) {
  auto args = std::make_shared<DetectArgs>();
  app->add_option("media", args->media, "video or photo (anything FFmpeg reads)")->required();
  app->add_option("--out", args->out_path, "digitised CSV to write")->required();
  app->add_option("--family", args->family, "AprilTag family")->default_val("tag36h11");
  app->add_option("--fields", args->fields, "split interlaced video into fields: auto (as flagged), off, tff, bff")
      ->check(CLI::IsMember({"auto", "off", "tff", "bff"}))->default_val("auto");
  app->add_option("--fps", args->fps, "ignore the timestamps: time = frame / FPS (for broken containers)")->check(CLI::PositiveNumber);
  app->add_option("--full-frame-every", args->full_frame_interval, "search the whole frame every N frames for new tags")
      ->check(CLI::Range(1, 10000))->default_val(10);
  app->add_flag("--no-tracking", args->no_tracking, "search the whole frame every frame (slower)");
  app->add_option("--quad-decimate", args->quad_decimate, "decimation of the whole-frame search (1: full resolution)")
      ->check(CLI::Range(1.0, 8.0))->default_val(2.0);
  app->add_option("--min-margin", args->min_margin, "drop detections with a decision margin below this")->default_val(15.0);
  return [args] { return RunDetect(*args); };
}

}  // namespace dltsync
