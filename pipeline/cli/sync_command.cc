// dltsync sync --dlt DLT.csv --uv UV1.csv --uv UV2.csv [--uv ...] [--object OBJECT.json] --out REPORT.json
#include <cmath>
#include <cstdio>
#include <memory>

#include "dltsync/io/atomic_file.h"
#include "dltsync/io/dlt_csv.h"
#include "dltsync/io/object_json.h"
#include "dltsync/io/report_json.h"
#include "pipeline/calibrate.h"
#include "pipeline/cli/commands.h"
#include "pipeline/cli/options.h"
#include "pipeline/inputs.h"
#include "pipeline/synchronise.h"

namespace dltsync {
namespace {

struct SyncArgs {
  const CLI::App* app = nullptr;  // for the options used, in the report
  std::string dlt_path;
  std::vector<std::string> uv_paths;
  std::string out_path;
  SyncOptions sync;
  std::string uv_columns = "u,v";
  UvCsvOptions uv;  // the weight column; u and v from uv_columns
  std::vector<double> dltdv_heights;
  std::string object_path;  // control points for the refinement, from the uv files
  CameraCalibrationOptions calibration;
  std::string dlt_out_path;
};

// The CSVs do not say whether their rows are frames or fields: the offset is
// given in the camera's own steps between rows' times.
void PrintSummary(const SyncResult& r, bool free_rate) {
  for (const CameraSync& c : r.cameras) {
    if (c.is_reference) {
      std::printf("%s: reference\n", c.name.c_str());
      continue;
    }
    std::printf("%s", CameraSummaryLine(c, "frame steps", free_rate, r.interval_includes_calibration, "").c_str());
    if (c.note.empty() && std::isfinite(c.sigma)) std::printf("; sigma %.4g, k %.4g", c.sigma, c.k);
    std::printf("\n");
  }
  for (const CameraSync& c : r.cameras)
    if (c.line_time_estimated) std::printf("%s\n", LineTimeSummaryLine(c).c_str());
  std::printf("R = %.4g over %d markers and %d reference frames (the detections' noise alone: %.4g)\n",
              r.global_rms_distance, r.markers_used, r.frames_used, r.noise_rms_distance);
  const std::string refinement = RefinementSummaryLine(r.calibration, "object units");
  if (!refinement.empty()) std::printf("%s\n", refinement.c_str());
  std::printf("genlock: %s (%s)\n", ToString(r.genlock), r.reason.c_str());
}

// The object's points in the digitised files, at their medians over the
// frames chosen (as calibrate takes them).
bool ControlPoints(const SyncArgs& args, const CameraSource& cameras,
                   std::vector<std::vector<ControlPointObservation>>* control, std::string* error) {
  CalibrationObject object;
  CalibrationResult calibration;
  if (!ReadObjectJson(args.object_path, &object, error) ||
      !CalibrateCameras(object, cameras, args.calibration, &calibration, error))
    return false;
  *control = std::move(calibration.observations);
  return true;
}

int RunSync(const SyncArgs& args) {
  const std::string cmd = "sync";
  std::string error;
  const size_t comma = args.uv_columns.find(',');
  if (comma == std::string::npos)
    return Fail(cmd, "--uv-columns '" + args.uv_columns + "': expected two names, U,V", kExitUsage);
  UvCsvOptions uv = args.uv;
  uv.u_column = args.uv_columns.substr(0, comma);
  uv.v_column = args.uv_columns.substr(comma + 1);
  if (args.sync.reference < 0 || args.sync.reference >= static_cast<int>(args.uv_paths.size()))
    return Fail(cmd,
                "--reference " + std::to_string(args.sync.reference + 1) + ": there are " +
                    std::to_string(args.uv_paths.size()) + " cameras",
                kExitUsage);
  if (args.sync.line_time_s.size() > 1 && args.sync.line_time_s.size() != args.uv_paths.size())
    return Fail(cmd,
                "--line-time: " + std::to_string(args.sync.line_time_s.size()) + " line times for " +
                    std::to_string(args.uv_paths.size()) + " cameras; give one for every camera, or one each",
                kExitUsage);
  if (!args.sync.IsValid(&error)) return Fail(cmd, error, kExitUsage);
  std::vector<Dlt> dlts;
  DigitisedSpool cameras;
  std::vector<std::string> warnings;
  if (!SpoolDigitisedCsvs(args.uv_paths, uv, &cameras, &warnings, &error) ||
      !LoadDlts(args.dlt_path, args.uv_paths.size(), args.dltdv_heights, &dlts, &warnings, &error))
    return Fail(cmd, error, kExitFailed);
  PrintWarnings(warnings);
  std::vector<std::vector<ControlPointObservation>> control;
  if (!args.object_path.empty() && !ControlPoints(args, cameras, &control, &error))
    return Fail(cmd, error, kExitFailed);
  SyncResult result;
  std::vector<Dlt> used;
  if (!Synchronise(cameras, dlts, control, args.sync, &result, &used, &error)) return Fail(cmd, error, kExitFailed);
  Provenance provenance{g_command_line, args.uv_paths, OptionsUsed(*args.app)};
  provenance.inputs.insert(provenance.inputs.begin(), args.dlt_path);
  if (!WriteFileAtomically(args.out_path, FormatReportJson(result, provenance), &error) ||
      (!args.dlt_out_path.empty() && !WriteFileAtomically(args.dlt_out_path, FormatDltCsv(used), &error)))
    return Fail(cmd, error, kExitFailed);
  PrintSummary(result, args.sync.free_rate);
  if (result.offset_moves) PrintWarnings({"a constant offset may not fit: " + result.drift});
  if (!result.residual_note.empty()) PrintWarnings({result.residual_note});
  return kExitOk;
}

}  // namespace

CommandRunner AddSyncCommand(CLI::App* app) {
  auto args = std::make_shared<SyncArgs>();
  args->app = app;
  app->add_option("--dlt", args->dlt_path, "DLT CSV, one column per camera")->required();
  app->add_option("--uv", args->uv_paths, "digitised CSV of one camera; repeat per camera, in order (at least 2)")
      ->required()
      ->type_name("UV.csv")
      ->expected(2, CLI::detail::expected_max_vector_size);
  app->add_option("--out", args->out_path, "sync report JSON to write")->required();
  AddSyncOptions(app, &args->sync);
  app->add_option("--bootstrap", args->sync.bootstrap_replicates, "bootstrap replicates for the 95% interval")
      ->check(CLI::Range(50, 100000))
      ->default_val(400);
  app->add_option("--seed", args->sync.seed, "seed of the bootstrap")->default_val(1);
  app->add_option("--uv-columns", args->uv_columns, "the CSV columns to read u and v from")->default_val("u,v");
  AddWeightColumnOption(app, &args->uv);
  AddDltdvOption(app, "the DLT file is in DLTdv/Argus's convention; the images' heights, px (H or H1,H2,...)",
                 &args->dltdv_heights);
  app->add_option("--object", args->object_path,
                  "calibration object JSON: its points in the --uv files refine the DLTs jointly with the timing "
                  "(--refine-calibration)");
  AddFrameRangeOption(app, "--calib-frames", "frames to take the object's points from, A:B (default all)",
                      &args->calibration.first_frame, &args->calibration.last_frame);
  app->add_option("--dlt-out", args->dlt_out_path, "write the DLTs the offsets come from (refined or as given)");
  return [args] { return RunSync(*args); };
}

}  // namespace dltsync
