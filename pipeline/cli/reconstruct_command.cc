// dltsync reconstruct --dlt DLT.csv --uv UV1.csv --uv UV2.csv [...] --report REPORT.json --out POINTS.csv|.trc|.c3d
#include <filesystem>
#include <iostream>
#include <memory>

#include "dltsync/io/atomic_file.h"
#include "dltsync/io/c3d.h"
#include "dltsync/io/points_csv.h"
#include "dltsync/io/report_json.h"
#include "pipeline/cli/commands.h"
#include "pipeline/cli/options.h"
#include "pipeline/inputs.h"
#include "pipeline/reconstruct.h"

namespace dltsync {
namespace {

struct ReconstructArgs {
  std::string dlt_path;
  std::vector<std::string> uv_paths;
  std::string report_path;
  std::string out_path;
  std::string units = "m";
  std::string markers_path;
  std::vector<double> dltdv_heights;
  UvCsvOptions uv;
};

// The points to out_path, in the format its extension names; written piece
// by piece, whole on disk or not at all.
bool WritePoints(const ReconstructArgs& args, const TrajectorySequence& points, double rate_hz,
                 const std::map<std::string, std::string>& labels, std::string* error) {
  const std::string ext = std::filesystem::path(args.out_path).extension().string();
  const std::string name = std::filesystem::path(args.out_path).filename().string();
  AtomicFileWriter out;
  const TextSink sink = [&out](const std::string& piece, std::string* e) { return out.Write(piece, e); };
  return out.Open(args.out_path, error) &&
         (ext == ".csv"   ? WritePointsCsv(points, sink, error)
          : ext == ".trc" ? WriteTrc(points, rate_hz, args.units, name, labels, sink, error)
                          : WriteC3d(points, rate_hz, args.units, labels, sink, error)) &&
         out.Commit(error);
}

int RunReconstruct(const ReconstructArgs& args) {
  const std::string cmd = "reconstruct";
  std::string error;
  const std::string ext = std::filesystem::path(args.out_path).extension().string();
  if (ext != ".csv" && ext != ".trc" && ext != ".c3d")
    return Fail(cmd, "--out " + args.out_path + ": give a .csv, .trc or .c3d file", kExitUsage);
  MarkerSet markers;
  std::vector<Dlt> dlts;
  std::vector<ClockMapping> mappings;
  ReconstructOptions options;
  DigitisedSpool cameras;
  std::vector<std::string> warnings;
  if ((!args.markers_path.empty() && !ReadMarkerSet(args.markers_path, &markers, &error)) ||
      !LoadDlts(args.dlt_path, args.uv_paths.size(), args.dltdv_heights, &dlts, &warnings, &error) ||
      !ReadReportMappings(args.report_path, &mappings, &options.reference, &error))
    return Fail(cmd, error, kExitFailed);
  if (mappings.size() != args.uv_paths.size())
    return Fail(cmd,
                args.report_path + ": describes " + std::to_string(mappings.size()) + " cameras but " +
                    std::to_string(args.uv_paths.size()) + " --uv files were given",
                kExitFailed);
  if (!SpoolDigitisedCsvs(args.uv_paths, args.uv, &cameras, &warnings, &error)) return Fail(cmd, error, kExitFailed);
  PrintWarnings(warnings);
  ReconstructedPoints points;
  if (!Reconstruct(cameras, dlts, mappings, options, &points, &error)) return Fail(cmd, error, kExitFailed);
  const double rate_hz = 1.0 / cameras.Extent(options.reference).frame_period_s;
  if (!WritePoints(args, points.points(), rate_hz, markers.labels, &error)) return Fail(cmd, error, kExitFailed);
  std::cout << points.points().size() << " 3D points written to " << args.out_path << "\n";
  return kExitOk;
}

}  // namespace

CommandRunner AddReconstructCommand(CLI::App* app) {
  auto args = std::make_shared<ReconstructArgs>();
  app->add_option("--dlt", args->dlt_path, "DLT CSV, one column per camera")->required();
  app->add_option("--uv", args->uv_paths, "digitised CSV of one camera; repeat per camera, in order")
      ->required()
      ->type_name("UV.csv")
      ->expected(2, CLI::detail::expected_max_vector_size);
  app->add_option("--report", args->report_path, "sync report JSON (from dltsync sync)")->required();
  app->add_option("--out", args->out_path, "points3d .csv, .trc or .c3d to write")->required();
  app->add_option("--units", args->units, "object units, written into the TRC and C3D")->default_val("m");
  app->add_option("--markers", args->markers_path, "marker set JSON: labels for the TRC and C3D");
  AddDltdvOption(app, "the DLT file is in DLTdv/Argus's convention; the images' heights, px", &args->dltdv_heights);
  AddWeightColumnOption(app, &args->uv);
  return [args] { return RunReconstruct(*args); };
}

}  // namespace dltsync
