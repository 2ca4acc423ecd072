// dltsync calibrate --object OBJECT.json --uv UV1.csv [--uv UV2.csv ...] --out DLT.csv [--model 11|12|16|auto]
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>

#include "dltsync/dlt/calibrate.h"
#include "dltsync/io/atomic_file.h"
#include "dltsync/io/dlt_csv.h"
#include "dltsync/io/interop.h"
#include "dltsync/io/object_json.h"
#include "pipeline/commands.h"
#include "pipeline/inputs.h"
#include "pipeline/stages.h"

namespace dltsync {
namespace {

struct CalibrateArgs {
  std::string object_path;
  std::vector<std::string> uv_paths;
  std::string out_path;
  std::string frames;
  int model = 11;
  std::string dltdv;
};

int RunCalibrate(const CalibrateArgs& args) {
  std::string error;
  CalibrationObject object;
  if (!ReadObjectJson(args.object_path, &object, &error)) {
    std::cerr << "dltsync calibrate: " << error << "\n";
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
  CalibrationResult calibration;
  if (!CalibrateCameras(object, cameras, first, last, args.model, &calibration, &error)) {
    std::cerr << "dltsync calibrate: " << error << "\n";
    return 1;
  }
  PrintCalibration(calibration, cameras, object.units);
  std::vector<double> heights;
  if (!args.dltdv.empty()) {
    if (!ParseHeights(args.dltdv, &heights) || (heights.size() != 1 && heights.size() != calibration.dlts.size())) {
      std::cerr << "dltsync calibrate: --dltdv '" << args.dltdv << "': expected one image height, or one per camera\n";
      return 2;
    }
    for (size_t c = 0; c < calibration.dlts.size(); ++c)
      calibration.dlts[c] = DltToDltdv(calibration.dlts[c], heights.size() == 1 ? heights[0] : heights[c]);
  }
  if (!WriteFileAtomically(args.out_path, FormatDltCsv(calibration.dlts), &error)) {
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
  app->add_option("--out", args->out_path, "DLT CSV to write (11, 12 or 16 lines by --model, one column per --uv)")->required();
  app->add_option("--frames", args->frames,
                  "frames A:B to take the control points from (default: all); each point at its median position");
  AddDltModelOption(app, &args->model);
  app->add_option("--dltdv", args->dltdv, "write the DLT in DLTdv/Argus's convention; the images' heights, px");
  return [args] { return RunCalibrate(*args); };
}

}  // namespace dltsync
