// dltsync calibrate --object OBJECT.json --uv UV1.csv [--uv UV2.csv ...] --out DLT.csv [--model 11|12|16|auto]
#include <algorithm>
#include <cstdio>
#include <memory>

#include "dltsync/io/atomic_file.h"
#include "dltsync/io/dlt_csv.h"
#include "dltsync/io/interop.h"
#include "pipeline/calibrate.h"
#include "pipeline/cli/commands.h"
#include "pipeline/cli/options.h"
#include "pipeline/inputs.h"

namespace dltsync {
namespace {

struct CalibrateArgs {
  std::string object_path;
  std::vector<std::string> uv_paths;
  std::string out_path;
  CameraCalibrationOptions calibration;
  std::vector<double> dltdv_heights;
};

// Per camera: the points, each model's reprojection and held-out RMS, the
// one recommended and the one used; then the DLT error.
void PrintCalibration(const CalibrationResult& r, const CameraSource& cameras, const std::string& units) {
  for (size_t c = 0; c < r.per_camera.size(); ++c) {
    const DltCalibration& cal = r.per_camera[c];
    const auto worst = std::max_element(cal.reprojection_error_px.begin(), cal.reprojection_error_px.end());
    std::printf("%s: %zu control points; model: reprojection RMS, held-out RMS (px)\n", cameras.Extent(c).name.c_str(),
                r.observations[c].size());
    for (const DltModelAssessment& m : r.models[c]) {
      const bool used = m.parameters == r.dlts[c].parameter_count();
      if (m.calibration.ok())
        std::printf("  %2d: %.3f, %.3f%s%s\n", m.parameters, m.calibration.rms_reprojection_px, m.rms_held_out_px,
                    m.parameters == r.recommended[c] ? "  recommended" : "", used ? "  used" : "");
      else
        std::printf("  %2d: %s\n", m.parameters, m.calibration.message.c_str());
    }
    std::printf("  worst point under the DLT used: %s %.3f px\n",
                r.observations[c][worst - cal.reprojection_error_px.begin()].name.c_str(), *worst);
    if (r.recommended[c] != 0 && r.recommended[c] != r.dlts[c].parameter_count())
      std::printf("  note: the held-out errors favour the %d-parameter DLT here (--model %d)\n", r.recommended[c],
                  r.recommended[c]);
  }
  if (r.dlts.size() >= 2)
    std::printf("DLT error (control points reconstructed from all cameras): %.4f %s RMS over %d points\n",
                r.dlt_error.rms_error, units.c_str(), r.dlt_error.points_used);
}

int RunCalibrate(const CalibrateArgs& args) {
  const std::string cmd = "calibrate";
  std::string error;
  if (!args.calibration.IsValid(&error)) return Fail(cmd, error, kExitUsage);
  if (!args.dltdv_heights.empty() && args.dltdv_heights.size() != 1 &&
      args.dltdv_heights.size() != args.uv_paths.size())
    return Fail(cmd, "--dltdv: give one image height, or one per camera", kExitUsage);
  CalibrationObject object;
  DigitisedSpool cameras;
  std::vector<std::string> warnings;
  if (!ReadObjectJson(args.object_path, &object, &error) ||
      !SpoolDigitisedCsvs(args.uv_paths, {}, &cameras, &warnings, &error))
    return Fail(cmd, error, kExitFailed);
  PrintWarnings(warnings);
  CalibrationResult calibration;
  if (!CalibrateCameras(object, cameras, args.calibration, &calibration, &error)) return Fail(cmd, error, kExitFailed);
  PrintWarnings(calibration.warnings);
  PrintCalibration(calibration, cameras, object.units);
  const std::vector<double>& h = args.dltdv_heights;
  if (!h.empty())
    for (size_t c = 0; c < calibration.dlts.size(); ++c)
      calibration.dlts[c] = DltToDltdv(calibration.dlts[c], h.size() == 1 ? h[0] : h[c]);
  if (!WriteFileAtomically(args.out_path, FormatDltCsv(calibration.dlts), &error)) return Fail(cmd, error, kExitFailed);
  return kExitOk;
}

}  // namespace

CommandRunner AddCalibrateCommand(CLI::App* app) {
  auto args = std::make_shared<CalibrateArgs>();
  app->add_option("--object", args->object_path, "calibration object JSON (docs/formats.md)")->required();
  app->add_option("--uv", args->uv_paths, "digitised CSV of one camera; repeat per camera, in order")->required();
  app->add_option("--out", args->out_path, "DLT CSV to write (11, 12 or 16 lines by --model, one column per --uv)")
      ->required();
  AddFrameRangeOption(app, "--frames",
                      "frames A:B to take the control points from (default: all); each point at its median position",
                      &args->calibration.first_frame, &args->calibration.last_frame);
  AddDltModelOption(app, &args->calibration.parameters);
  AddDltdvOption(app, "write the DLT in DLTdv/Argus's convention; the images' heights, px", &args->dltdv_heights);
  return [args] { return RunCalibrate(*args); };
}

}  // namespace dltsync
