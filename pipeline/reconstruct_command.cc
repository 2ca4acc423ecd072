// dltsync reconstruct --dlt DLT.csv --uv UV1.csv --uv UV2.csv [...] --report REPORT.json --out POINTS.csv|.trc
#include <filesystem>
#include <iostream>
#include <memory>

#include "dltsync/io/atomic_file.h"
#include "dltsync/io/c3d.h"
#include "dltsync/io/points_csv.h"
#include "dltsync/io/report_json.h"
#include "dltsync/sync/offset_search.h"
#include "dltsync/sync/trajectories.h"
#include "pipeline/commands.h"
#include "pipeline/inputs.h"

namespace dltsync {
namespace {

struct ReconstructArgs {
  std::string dlt_path;
  std::vector<std::string> uv_paths;
  std::string report_path;
  std::string out_path;
  std::string units = "m";
  std::string markers_path;
  std::string dltdv;
};

int RunReconstruct(const ReconstructArgs& args) {
  std::string error;
  const std::string ext = std::filesystem::path(args.out_path).extension().string();
  if (ext != ".csv" && ext != ".trc" && ext != ".c3d") {
    std::cerr << "dltsync reconstruct: --out " << args.out_path << ": give a .csv, .trc or .c3d file\n";
    return 2;
  }
  std::map<std::string, std::string> labels;
  if (!args.markers_path.empty() && !ReadMarkerSet(args.markers_path, &labels, &error)) {
    std::cerr << "dltsync reconstruct: " << error << "\n";
    return 1;
  }
  std::vector<double> heights;
  if (!args.dltdv.empty() && !ParseHeights(args.dltdv, &heights)) {
    std::cerr << "dltsync reconstruct: --dltdv '" << args.dltdv << "': expected image heights in px\n";
    return 2;
  }
  std::vector<CameraData> cameras;
  std::vector<Dlt> dlts;
  std::vector<CameraMapping> report;
  int reference = 0;
  if (!LoadCameras(args.uv_paths, {}, &cameras, &error) ||
      !LoadDlts(args.dlt_path, cameras.size(), &dlts, &error, heights) ||
      !ReadReportMappings(args.report_path, &report, &reference, &error)) {
    std::cerr << "dltsync reconstruct: " << error << "\n";
    return 1;
  }
  if (report.size() != cameras.size()) {
    std::cerr << "dltsync reconstruct: " << args.report_path << ": describes " << report.size() << " cameras but "
              << cameras.size() << " --uv files were given\n";
    return 1;
  }
  std::vector<ClockMapping> mappings;
  for (const CameraMapping& m : report) mappings.push_back({m.offset_s, m.rate});
  const auto samples = ReconstructTrajectories(cameras, TrackSplineOptions{}, dlts, mappings, reference);
  if (samples.empty()) {
    std::cerr << "dltsync reconstruct: no marker is seen by 2 or more cameras at the same instant\n";
    return 1;
  }
  const double rate_hz = 1.0 / cameras[reference].frame_period_s;
  const std::string name = std::filesystem::path(args.out_path).filename().string();
  // Written piece by piece, never whole in memory; whole on disk or not at all.
  AtomicFileWriter out;
  const TextSink sink = [&out](const std::string& piece, std::string* e) { return out.Write(piece, e); };
  if (!out.Open(args.out_path, &error) ||
      !(ext == ".csv"   ? WritePointsCsv(samples, sink, &error)
        : ext == ".trc" ? WriteTrc(samples, rate_hz, args.units, name, labels, sink, &error)
                        : WriteC3d(samples, rate_hz, args.units, labels, sink, &error)) ||
      !out.Commit(&error)) {
    std::cerr << "dltsync reconstruct: " << error << "\n";
    return 1;
  }
  std::cout << samples.size() << " 3D points written to " << args.out_path << "\n";
  return 0;
}

}  // namespace

CommandRunner AddReconstructCommand(CLI::App* app) {
  auto args = std::make_shared<ReconstructArgs>();
  app->add_option("--dlt", args->dlt_path, "DLT CSV, one column per camera")->required();
  app->add_option("--uv", args->uv_paths, "digitised CSV of one camera; repeat per camera, in order")
      ->required()
      ->expected(2, 1 << 20);
  app->add_option("--report", args->report_path, "sync report JSON (from dltsync sync)")->required();
  app->add_option("--out", args->out_path, "points3d .csv, .trc or .c3d to write")->required();
  app->add_option("--units", args->units, "object units, written into the TRC and C3D")->default_val("m");
  app->add_option("--markers", args->markers_path, "marker set JSON: labels for the TRC and C3D");
  app->add_option("--dltdv", args->dltdv, "the DLT file is in DLTdv/Argus's convention; the images' heights, px");
  return [args] { return RunReconstruct(*args); };
}

}  // namespace dltsync
