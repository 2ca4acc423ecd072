// dltsync run VIDEO1 VIDEO2 [...] --object OBJECT.json --out DIR
// dltsync check-genlock VIDEO1 VIDEO2 [...] --object OBJECT.json
// Parse, call the pipeline (pipeline/run.h, reconstruct.h, outputs.h), print.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "dltsync/io/atomic_file.h"
#include "dltsync/io/points_csv.h"
#include "pipeline/cli/commands.h"
#include "pipeline/cli/options.h"
#include "pipeline/inputs.h"
#include "pipeline/outputs.h"
#include "pipeline/reconstruct.h"
#include "pipeline/run.h"
#include "pipeline/synchronise.h"

namespace dltsync {
namespace {

struct RunArgs {
  const CLI::App* app = nullptr;  // for the options used, in the report
  RunOptions run;
  DigitiseOptions digitise;             // the shared options (AddDigitiseOptions)
  std::string blobs;                    // "", bright or dark
  std::vector<std::string> blob_names;  // first-frame positions, one file per video
  double blob_min_contrast = 40.0;
  // run only
  std::string out_dir;
  bool force = false;
  std::string markers_path;
  bool object_points_in_trc = false;
  int fill_gaps = 0;
  bool smooth = false;
  std::string status_path;  // --status-json
};

// What a run ended with, for --status-json: its exit status, the message it
// failed with and its warnings (the calibration's figures come from the
// run's state). A workflow reads it instead of parsing the terminal output.
struct RunStatus {
  int exit_status = kExitOk;
  std::string message;
  std::vector<std::string> warnings;

  int Failed(const std::string& command, const std::string& why, int status) {
    message = why;
    exit_status = status;
    return Fail(command, why, status);
  }
  void Warn(const std::vector<std::string>& more) {
    PrintWarnings(more);
    warnings.insert(warnings.end(), more.begin(), more.end());
  }
};

void AddCommonOptions(CLI::App* app, RunArgs* args) {
  RunOptions& run = args->run;
  app->add_option("videos", run.videos, "the videos, one per camera, in order (at least 2)")
      ->required()
      ->type_name("VIDEO")
      ->expected(2, CLI::detail::expected_max_vector_size);
  app->add_option("--object", run.object_path,
                  "calibration object JSON (docs/formats.md); optional with --dlt, where it only names the object's "
                  "points and their units");
  app->add_option("--dlt", run.dlt_path, "use these DLTs instead of calibrating from the videos");
  app->add_option("--units", run.units, "with --dlt and no --object: the DLTs' object units (default m)");
  app->add_option("--calib-video", run.calib_videos,
                  "calibrate from these videos of the object, one per camera, in order");
  AddFrameRangeOption(app, "--calib-frames",
                      "calibrate from frames A:B (default: every frame, the object standing still)",
                      &run.calibration.first_frame, &run.calibration.last_frame);
  AddDigitiseOptions(app, &args->digitise);
  AddSyncOptions(app, &run.sync);
  AddDltModelOption(app, &run.calibration.parameters);
  AddDltdvOption(app, "the --dlt file is in DLTdv/Argus's convention; the images' heights, px", &run.dltdv_heights);
  app->add_option("--blobs", args->blobs,
                  "round blob markers instead of AprilTags: bright (retro-reflective) or dark (painted); needs "
                  "--blob-names for every video, so that the cameras name them alike")
      ->check(CLI::IsMember({"bright", "dark"}));
  app->add_option("--blob-names", args->blob_names,
                  "first-frame positions of one video's blobs, {\"markers\": [{\"name\": \"l_wrist\", "
                  "\"uv\": [u, v]}, ...]}; one per video, in order (the object's points among them, unless --dlt)");
  app->add_option("--blob-min-contrast", args->blob_min_contrast, "grey levels a blob stands from its local background")
      ->check(kPositive)
      ->default_val(40);
}

// The digitising options, one per video: blobs are named by each video's
// own first-frame positions, so that the names agree across cameras. Returns the exit
// status of a failure, or kExitOk.
int MakeDigitiseOptions(const RunArgs& args, RunOptions* run, std::string* error) {
  const DigitiseOptions& d = args.digitise;
  run->digitise.assign(1, d);
  const size_t n = run->videos.size();
  if (args.blobs.empty()) {
    if (args.blob_names.empty()) return kExitOk;
    *error = "--blob-names needs --blobs bright|dark";
    return kExitUsage;
  }
  if (args.blob_names.size() != n) {
    *error = "--blobs: give one --blob-names file of first-frame positions per video (" + std::to_string(n) +
             "), in order; " + std::to_string(args.blob_names.size()) + " given";
    return kExitFailed;
  }
  run->digitise.assign(n, d);
  for (size_t i = 0; i < n; ++i) {
    BlobTrackerOptions blobs;
    if (!MakeBlobTrackerOptions(args.blobs == "bright", args.blob_min_contrast, args.blob_names[i], &blobs, error))
      return kExitFailed;
    run->digitise[i].blobs = blobs;
  }
  return kExitOk;
}

// On a terminal, a line of frames digitised per camera, redrawn; else one
// line when digitising starts (a log shows the long work has begun).
DigitiseProgress ProgressLine(size_t videos) {
  const bool tty = isatty(STDERR_FILENO);
  if (!tty) std::fprintf(stderr, "digitising %zu videos\n", videos);
  return [tty](const std::vector<int>& frames) {
    if (!tty) return;
    std::string line = "\rdigitising:";
    for (size_t i = 0; i < frames.size(); ++i) line += " cam" + std::to_string(i + 1) + " " + std::to_string(frames[i]);
    std::fprintf(stderr, "%s frames", line.c_str());
  };
}

// Options, inputs and digitising up to the sync, as run and check-genlock
// share it; the exit status of a failure, or kExitOk.
int Prepare(const RunArgs& args, RunOptions* run, RunState* state, std::string* error) {
  *run = args.run;
  const int status = MakeDigitiseOptions(args, run, error);
  if (status != kExitOk) return status;
  if (!run->IsValid(error)) return kExitUsage;
  return PrepareRun(*run, state, error) ? kExitOk : kExitFailed;
}

int Synchronised(const std::string& cmd, const RunOptions& run, RunState* state, RunStatus* status) {
  std::string error;
  const bool ok = DigitiseCalibrateSynchronise(run, ProgressLine(run.videos.size()), state, &error);
  if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");
  for (size_t i = 0; i < state->digitised.size(); ++i)
    for (const std::string& w : state->digitised[i].warnings) status->Warn({run.videos[i] + ": " + w});
  status->Warn(RepeatedMarkerWarnings(state->cameras, run.videos));
  status->Warn(state->calibration.warnings);
  return ok ? kExitOk : status->Failed(cmd, error, kExitFailed);
}

// With --tag-centres model or auto: how many of each video's detections
// their pattern's fit measured (a fit refused keeps the detection's
// corners).
void PrintModelFits(const RunOptions& run, const RunState& s) {
  std::string line, rule;
  for (size_t i = 0; i < s.digitised.size(); ++i) {
    const DigitiseOptions& o = run.DigitiseOptionsFor(i);
    if (!o.FitsTagPatterns()) continue;
    // One rule for all, unless fields and frames differ (its numbers count both).
    const std::string camera_rule = PatternFitRule(o.tags, s.digitised[i].fields);
    if (rule.find(camera_rule) == std::string::npos) rule += (rule.empty() ? "" : "; ") + camera_rule;
    const std::string& name = i < s.sync.cameras.size() ? s.sync.cameras[i].name : run.videos[i];
    line += (line.empty() ? "" : ", ") + name + " " + PatternFitCount(s.digitised[i], o.tags.detector.centres);
  }
  if (!line.empty()) std::printf("tag detections: %s (%s)\n", line.c_str(), rule.c_str());
}

void PrintSummary(const RunOptions& run, const RunState& s) {
  for (size_t i = 0; i < s.sync.cameras.size(); ++i) {
    const CameraSync& c = s.sync.cameras[i];
    if (c.is_reference) continue;
    const bool fields = i < s.digitised.size() && s.digitised[i].fields;
    std::printf("%s\n", CameraSummaryLine(c, fields ? "fields" : "frames", run.sync.free_rate,
                                          s.sync.interval_includes_calibration, s.object.units)
                            .c_str());
  }
  for (const CameraSync& c : s.sync.cameras)
    if (c.line_time_estimated) std::printf("%s\n", LineTimeSummaryLine(c).c_str());
  std::printf("genlock: %s: %s\n", ToString(s.sync.genlock), s.sync.reason.c_str());
  if (!s.calibration.per_camera.empty()) {
    std::printf("DLT parameters");
    for (const Dlt& d : s.calibration.dlts) std::printf(" %d", d.parameter_count());
    std::printf("; reprojection RMS");
    for (const auto& c : s.calibration.per_camera) std::printf(" %.3f", c.rms_reprojection_px);
    std::printf(" px; DLT error %.4f %s over %d points\n", s.calibration.dlt_error.rms_error, s.object.units.c_str(),
                s.calibration.dlt_error.points_used);
  }
  const std::string refinement = RefinementSummaryLine(s.sync.calibration, s.object.units);
  if (!refinement.empty()) std::printf("%s\n", refinement.c_str());
  PrintModelFits(run, s);
  std::printf("used %d moving markers over %d reference frames; R = %.4g %s (the detections' noise alone: %.4g %s)\n",
              s.sync.markers_used, s.sync.frames_used, s.sync.global_rms_distance, s.object.units.c_str(),
              s.sync.noise_rms_distance, s.object.units.c_str());
}

int RunRunSteps(const RunArgs& args, RunState* state, RunStatus* result) {
  const std::string cmd = "run";
  std::string error;
  RunOptions run;
  RunOutputOptions outputs;
  outputs.dir = args.out_dir;
  outputs.object_points_in_trc = args.object_points_in_trc;
  const int status = Prepare(args, &run, state, &error);
  if (status != kExitOk) return result->Failed(cmd, error, status);
  if (!CheckOutputDirectory(args.out_dir, args.force, &error) ||
      (!args.markers_path.empty() && !ReadMarkerSet(args.markers_path, &outputs.markers, &error)))
    return result->Failed(cmd, error, kExitFailed);
  if (Synchronised(cmd, run, state, result) != kExitOk) return kExitFailed;
  ReconstructOptions reconstruct;
  reconstruct.reference = state->sync.reference;
  reconstruct.fill_gaps = args.fill_gaps;
  reconstruct.smooth = args.smooth;
  reconstruct.window_s = run.sync.sync_span_s;
  reconstruct.splines = run.sync.splines;
  reconstruct.spline_cache = state->splines.get();
  ReconstructedPoints points;
  std::vector<ClockMapping> mappings(state->sync.cameras.begin(), state->sync.cameras.end());
  if (!Reconstruct(state->cameras, state->dlts, mappings, reconstruct, &points, &error))
    return result->Failed(cmd, "reconstruction: " + error, kExitFailed);
  outputs.provenance = {g_command_line, run.videos, OptionsUsed(*args.app)};
  if (!run.object_path.empty()) outputs.provenance.inputs.push_back(run.object_path);
  if (!WriteRunOutputs(*state, points.points(), outputs, &error)) return result->Failed(cmd, error, kExitFailed);
  PrintSummary(run, *state);
  if (!state->sync.determined)
    result->Warn(
        {"the 3D points are reconstructed at the best candidate offset, which the motion does not pin "
         "down: they may be wrong"});
  if (state->sync.offset_moves) result->Warn({"a constant offset may not fit: " + state->sync.drift});
  if (!state->sync.residual_note.empty()) result->Warn({state->sync.residual_note});
  std::printf("%zu 3D points; results in %s\n", points.points().size(), args.out_dir.c_str());
  return kExitOk;
}

nlohmann::json CalibrationStatusJson(const CalibrationResult& c, const std::string& units) {
  nlohmann::json cameras = nlohmann::json::array();
  for (size_t i = 0; i < c.per_camera.size(); ++i)
    cameras.push_back(
        {{"parameters", c.dlts[i].parameter_count()}, {"rms_reprojection_px", c.per_camera[i].rms_reprojection_px}});
  return {{"dlt_error", c.dlt_error.rms_error},
          {"dlt_error_points", c.dlt_error.points_used},
          {"units", units},
          {"cameras", cameras}};
}

// --status-json FILE, written whole whether the run succeeded or not; the
// calibration's figures once every camera was calibrated (null with --dlt).
bool WriteRunStatus(const std::string& path, const RunArgs& args, const RunState& state, const RunStatus& s,
                    std::string* error) {
  nlohmann::json j = {{"command", g_command_line},
                      {"exit_status", s.exit_status},
                      {"message", s.message},
                      {"warnings", s.warnings},
                      {"out", args.out_dir}};
  const CalibrationResult& c = state.calibration;
  const bool calibrated = !c.per_camera.empty() && c.per_camera.size() == c.dlts.size();
  j["calibration"] = calibrated ? CalibrationStatusJson(c, state.object.units) : nlohmann::json(nullptr);
  return WriteFileAtomically(path, j.dump(1) + "\n", error);
}

int RunRun(const RunArgs& args) {
  RunState state;
  RunStatus status;
  status.exit_status = RunRunSteps(args, &state, &status);
  std::string error;
  if (!args.status_path.empty() && !WriteRunStatus(args.status_path, args, state, status, &error))
    return Fail("run", "--status-json: " + error, kExitFailed);
  return status.exit_status;
}

int RunCheckGenlock(const RunArgs& args) {
  const std::string cmd = "check-genlock";
  std::string error;
  RunOptions run;
  RunState state;
  const int status = Prepare(args, &run, &state, &error);
  if (status != kExitOk) return Fail(cmd, error, status);
  RunStatus outcome;
  if (Synchronised(cmd, run, &state, &outcome) != kExitOk) return kExitFailed;
  const GenlockCheck check = CheckGenlock(state.sync);
  const CameraSync& worst = state.sync.cameras[check.worst];
  std::printf("%s: %s offset %+.3f ms, 95%% interval [%+.3f, %+.3f] ms; %s\n", ToString(check.verdict),
              worst.name.c_str(), worst.offset_s * 1e3, worst.ci95_s[0] * 1e3, worst.ci95_s[1] * 1e3,
              check.reason.c_str());
  std::printf("%s\n", check.drift.c_str());
  return check.verdict == GenlockVerdict::kGenlocked ? kExitOk : kExitNotGenlocked;
}

}  // namespace

CommandRunner AddRunCommand(CLI::App* app) {
  auto args = std::make_shared<RunArgs>();
  args->app = app;
  AddCommonOptions(app, args.get());
  app->add_option("--out", args->out_dir, "directory for the results")->required();
  app->add_flag("--force", args->force, "replace a run already in --out");
  app->add_option("--fill-gaps", args->fill_gaps,
                  "fill 3D gaps of up to N reference frames with the splines (marked filled)")
      ->check(kNonNegative);
  app->add_flag("--smooth", args->smooth, "smooth the 3D trajectories with GCV quintic splines");
  app->add_option(
      "--markers", args->markers_path,
      "marker set JSON: labels for the TRC and C3D and the report's stick figure, {\"tag0\": \"head\", ...}");
  app->add_flag("--trc-object-points", args->object_points_in_trc,
                "also write the calibration object's points into points3d.trc and .c3d (points3d.csv holds them "
                "always)");
  app->add_option("--status-json", args->status_path,
                  "also write how the run ended to this file, whether it succeeded or failed: exit status, "
                  "message, warnings, the calibration's errors (for workflows, pipeline/workflow)");
  return [args] { return RunRun(*args); };
}

CommandRunner AddCheckGenlockCommand(CLI::App* app) {
  auto args = std::make_shared<RunArgs>();
  args->app = app;
  AddCommonOptions(app, args.get());
  return [args] { return RunCheckGenlock(*args); };
}

}  // namespace dltsync
