// dltsync sync --dlt DLT.csv --uv UV1.csv --uv UV2.csv [--uv ...] --out REPORT.json
#include <cstdio>
#include <iostream>
#include <memory>

#include "dltsync/io/atomic_file.h"
#include "dltsync/io/report_json.h"
#include "dltsync/sync/offset_search.h"
#include "pipeline/commands.h"
#include "pipeline/inputs.h"

namespace dltsync {
namespace {

struct SyncArgs {
  const CLI::App* app = nullptr;  // for the options used, in the report
  std::string dlt_path;
  std::vector<std::string> uv_paths;
  std::string out_path;
  SyncCliOptions sync;
  int bootstrap = 400;
  unsigned seed = 1;
  std::string uv_columns = "u,v";
  std::string dltdv;
};

void PrintSummary(const SyncResult& r) {
  for (const CameraSync& c : r.cameras) {
    if (c.is_reference) {
      std::printf("%s: reference\n", c.name.c_str());
      continue;
    }
    std::printf("%s: offset %+.3f ms (%+.4f frames), 95%% interval [%+.3f, %+.3f] ms, rate %.7f, sigma %.4g, k %.4g\n",
                c.name.c_str(), c.offset_s * 1e3, c.offset_s / c.frame_period_s, c.ci95_s[0] * 1e3, c.ci95_s[1] * 1e3,
                c.rate, c.sigma, c.k);
    if (!c.note.empty()) std::printf("  note: %s\n", c.note.c_str());
  }
  std::printf("R = %.4g over %d markers and %d reference frames\n", r.global_rms_distance, r.markers_used,
              r.frames_used);
  std::printf("genlock: %s (%s)\n", ToString(r.genlock), r.reason.c_str());
}

int RunSync(const SyncArgs& args) {
  std::string error;
  UvCsvOptions uv;
  const size_t comma = args.uv_columns.find(',');
  if (comma == std::string::npos) {
    std::cerr << "dltsync sync: --uv-columns '" << args.uv_columns << "': expected two names, U,V\n";
    return 2;
  }
  uv.u_column = args.uv_columns.substr(0, comma);
  uv.v_column = args.uv_columns.substr(comma + 1);
  std::vector<double> heights;
  if (!args.dltdv.empty() && !ParseHeights(args.dltdv, &heights)) {
    std::cerr << "dltsync sync: --dltdv '" << args.dltdv << "': expected image heights in px, H or H1,H2,...\n";
    return 2;
  }
  std::vector<CameraData> cameras;
  std::vector<Dlt> dlts;
  if (!LoadCameras(args.uv_paths, uv, &cameras, &error) ||
      !LoadDlts(args.dlt_path, cameras.size(), &dlts, &error, heights)) {
    std::cerr << "dltsync sync: " << error << "\n";
    return 1;
  }
  if (args.sync.reference < 1 || args.sync.reference > static_cast<int>(cameras.size())) {
    std::cerr << "dltsync sync: --reference " << args.sync.reference << ": there are " << cameras.size()
              << " cameras\n";
    return 2;
  }
  SyncOptions options;
  options.reference = args.sync.reference - 1;
  options.max_offset_s = args.sync.max_offset_s;
  options.free_rate = args.sync.rate == "free";
  options.tolerance_s = args.sync.tolerance_s;
  options.sync_span_s = args.sync.span_s;
  options.bootstrap_replicates = args.bootstrap;
  options.seed = args.seed;
  if (!options.IsValid(&error)) {
    std::cerr << "dltsync sync: " << error << "\n";
    return 2;
  }
  const SyncResult result = FindOffsets(cameras, dlts, options);
  if (!result.ok) {
    std::cerr << "dltsync sync: " << result.message << "\n";
    return 1;
  }
  Provenance provenance{g_command_line, args.uv_paths, OptionsUsed(*args.app)};
  provenance.inputs.insert(provenance.inputs.begin(), args.dlt_path);
  if (!WriteFileAtomically(args.out_path, FormatReportJson(result, provenance), &error)) {
    std::cerr << "dltsync sync: " << error << "\n";
    return 1;
  }
  PrintSummary(result);
  return 0;
}

}  // namespace

CommandRunner AddSyncCommand(CLI::App* app) {
  auto args = std::make_shared<SyncArgs>();
  args->app = app;
  app->add_option("--dlt", args->dlt_path, "DLT CSV, one column per camera")->required();
  app->add_option("--uv", args->uv_paths, "digitised CSV of one camera; repeat per camera, in order (at least 2)")
      ->required()
      ->expected(2, 1 << 20);
  app->add_option("--out", args->out_path, "sync report JSON to write")->required();
  AddSyncCliOptions(app, &args->sync);
  app->add_option("--bootstrap", args->bootstrap, "bootstrap replicates for the 95% interval")
      ->check(CLI::Range(50, 100000))
      ->default_val(400);
  app->add_option("--seed", args->seed, "seed of the bootstrap")->default_val(1);
  app->add_option("--uv-columns", args->uv_columns, "the CSV columns to read u and v from")->default_val("u,v");
  app->add_option("--dltdv", args->dltdv,
                  "the DLT file is in DLTdv/Argus's convention; the images' heights, px (H or H1,H2,...)");
  return [args] { return RunSync(*args); };
}

}  // namespace dltsync
