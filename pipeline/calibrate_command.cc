// dltsync calibrate --object OBJECT.json --uv UV1.csv [--uv UV2.csv ...] --out DLT.csv
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>

#include "dltsync/dlt/calibrate.h"
#include "dltsync/io/atomic_file.h"
#include "dltsync/io/dlt_csv.h"
#include "dltsync/io/object_json.h"
#include "pipeline/commands.h"
#include "pipeline/inputs.h"

namespace dltsync {
namespace {

struct CalibrateArgs {
  std::string object_path;
  std::vector<std::string> uv_paths;
  std::string out_path;
  std::string frames;
  int model = 11;
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int RunCalibrate(const CalibrateArgs& args) {
  std::string error;
  CalibrationObject object;
  if (!ReadObjectJson(args.object_path, &object, &error)) {
    std::cerr << "dltsync calibrate: " << error << "\n";
    return 1;
  }
  if (args.model != 11) {
    std::cerr << "dltsync calibrate: --model " << args.model << ": only the 11-parameter DLT is implemented so far\n";
    return 1;
  }
  int first = 0, last = std::numeric_limits<int>::max();
  if (!args.frames.empty() && !ParseFrameRange(args.frames, &first, &last)) {
    std::cerr << "dltsync calibrate: --frames '" << args.frames << "': expected A:B with 0 <= A <= B\n";
    return 2;
  }
  std::vector<CameraData> cameras;
  if (!LoadCameras(args.uv_paths, {}, &cameras, &error)) {
    std::cerr << "dltsync calibrate: " << error << "\n";
    return 1;
  }
  std::vector<Dlt> dlts;
  std::vector<std::vector<ControlPointObservation>> observations;
  for (size_t c = 0; c < cameras.size(); ++c) {
    std::vector<ControlPointObservation> points;
    for (const auto& p : object.points) {
      const Track* t = cameras[c].Find(p.name);
      if (t == nullptr) continue;
      std::vector<double> u, v;
      for (const auto& s : t->samples)
        if (s.frame >= first && s.frame <= last) u.push_back(s.u_px), v.push_back(s.v_px);
      if (!u.empty()) points.push_back({p.name, p.xyz, {Median(u), Median(v)}});
    }
    const DltCalibration cal = CalibrateDlt(points);
    if (!cal.ok()) {
      std::cerr << "dltsync calibrate: " << args.uv_paths[c] << ": " << cal.message << " (" << points.size()
                << " of the object's " << object.points.size() << " points were seen)\n";
      return 1;
    }
    std::printf("%s: %zu control points, reprojection RMS %.3f px (worst %s %.3f px)\n", cameras[c].name.c_str(),
                points.size(), cal.rms_reprojection_px,
                points[std::max_element(cal.reprojection_error_px.begin(), cal.reprojection_error_px.end()) -
                       cal.reprojection_error_px.begin()]
                    .name.c_str(),
                *std::max_element(cal.reprojection_error_px.begin(), cal.reprojection_error_px.end()));
    dlts.push_back(cal.dlt);
    observations.push_back(points);
  }
  if (dlts.size() >= 2) {
    const DltErrorReport e = ComputeDltError(dlts, observations);
    std::printf("DLT error (control points reconstructed from all cameras): %.4f %s RMS over %d points\n", e.rms_error,
                object.units.c_str(), e.points_used);
  }
  if (!WriteFileAtomically(args.out_path, FormatDltCsv(dlts), &error)) {
    std::cerr << "dltsync calibrate: " << error << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

CommandRunner AddCalibrateCommand(CLI::App* app) {
  auto args = std::make_shared<CalibrateArgs>();
  app->add_option("--object", args->object_path, "calibration object JSON (interface.md)")->required();
  app->add_option("--uv", args->uv_paths, "digitised CSV of one camera; repeat per camera, in order")->required();
  app->add_option("--out", args->out_path, "DLT CSV to write (11 lines, one column per --uv)")->required();
  app->add_option("--frames", args->frames,
                  "frames A:B to take the control points from (default: all); each point at its median position");
  app->add_option("--model", args->model, "DLT model: 11 (12 and 16, with distortion, are not implemented yet)")
      ->default_val(11);
  return [args] { return RunCalibrate(*args); };
}

}  // namespace dltsync
