// dltsync import xypts XYPTS.csv --convention dltdv7|dltdv8|argus [--height H[,H2...]] --fps F --out-dir DIR
// dltsync import openpose KEYPOINT_DIR --fps F --out UV.csv
// dltsync export xypts --uv UV1.csv --uv UV2.csv ... --convention ... [--height H] --out XYPTS.csv
// Digitised data from other tools into dltsync's CSV (docs/formats.md), so
// that points digitised by hand (DLTdv, Argus) or by pose estimation
// (OpenPose, Pose2Sim) can be synchronised; and ours out to DLTdv's or
// Argus's layout, to inspect our digitising in their tools.
#include <filesystem>
#include <iostream>
#include <memory>

#include "dltsync/io/atomic_file.h"
#include "dltsync/io/interop.h"
#include "dltsync/io/uv_csv.h"
#include "pipeline/cli/commands.h"
#include "pipeline/cli/options.h"

namespace dltsync {
namespace {

struct ImportArgs {
  std::string input;
  std::string heights;
  std::string convention = "dltdv7";
  double fps = 0.0;
  std::string out_dir;
  std::string out_path;
  double min_confidence = 0.3;
  std::string model = "body25";
  CLI::App* xypts = nullptr;
  CLI::App* openpose = nullptr;
};

// The tool and the heights its convention needs; 2 (usage) after saying why.
int ToolAndHeights(const std::string& cmd, const std::string& convention, const std::string& text,
                   XyptsConvention* tool, std::vector<double>* heights) {
  ParseXyptsConvention(convention, tool);  // CLI11 checked the name
  if (!text.empty() && !ParseHeights(text, heights)) {
    std::cerr << "dltsync " << cmd << ": --height '" << text << "': expected image heights in px\n";
    return 2;
  }
  if (NeedsHeight(*tool) && heights->empty()) {
    std::cerr << "dltsync " << cmd << ": --convention " << convention
              << " measures y up from the bottom: give --height (the images' heights, px)\n";
    return 2;
  }
  return 0;
}

int ImportXypts(const ImportArgs& args) {
  const std::string cmd = "import xypts";
  XyptsConvention tool;
  std::vector<double> heights;
  if (const int usage = ToolAndHeights(cmd, args.convention, args.heights, &tool, &heights)) return usage;
  std::vector<std::vector<DigitisedRow>> rows;
  std::string error;
  if (!ReadXyptsCsv(args.input, tool, heights, args.fps, &rows, &error)) {
    std::cerr << "dltsync " << cmd << ": " << error << "\n";
    return 1;
  }
  std::filesystem::create_directories(args.out_dir);
  for (size_t c = 0; c < rows.size(); ++c) {
    const std::string path =
        (std::filesystem::path(args.out_dir) / ("cam" + std::to_string(c + 1) + "_uv.csv")).string();
    if (!WriteFileAtomically(path, FormatUvCsv(rows[c]), &error)) {
      std::cerr << "dltsync " << cmd << ": " << error << "\n";
      return 1;
    }
    std::cout << path << ": " << rows[c].size() << " points\n";
  }
  return 0;
}

int ImportOpenPose(const ImportArgs& args) {
  std::vector<DigitisedRow> rows;
  std::string error;
  if (!ReadOpenPoseDirectory(args.input, args.fps, args.min_confidence,
                             args.model == "body25b" ? Body25bNames() : Body25Names(), &rows, &error) ||
      !WriteFileAtomically(args.out_path, FormatUvCsv(rows), &error)) {
    std::cerr << "dltsync import openpose: " << error << "\n";
    return 1;
  }
  std::cout << args.out_path << ": " << rows.size() << " keypoints, each with its confidence as its weight\n";
  return 0;
}

void AddConventionOptions(CLI::App* app, std::string* convention, std::string* heights) {
  app->add_option("--convention", *convention,
                  "the tool's pixel convention: dltdv7 (DLTdv 5-7: x = u + 1, y = H - v), dltdv8 (x = u + 1, "
                  "y = v + 1) or argus (x = u, y = H - v); docs/formats.md")
      ->check(CLI::IsMember({"dltdv7", "dltdv8", "argus"}))
      ->default_val("dltdv7");
  app->add_option("--height", *heights, "image height(s), px, where y is measured up (dltdv7, argus): H or H1,H2,...");
}

struct ExportArgs {
  std::vector<std::string> uv_paths;
  std::string convention = "dltdv8";
  std::string heights;
  std::string out_path;
};

int ExportXypts(const ExportArgs& args) {
  const std::string cmd = "export xypts";
  XyptsConvention tool;
  std::vector<double> heights;
  if (const int usage = ToolAndHeights(cmd, args.convention, args.heights, &tool, &heights)) return usage;
  if (heights.size() > 1 && heights.size() != args.uv_paths.size()) {
    std::cerr << "dltsync " << cmd << ": --height: one for all cameras or one per --uv\n";
    return 2;
  }
  std::vector<std::vector<DigitisedRow>> cameras(args.uv_paths.size());
  std::string error;
  for (size_t c = 0; c < args.uv_paths.size(); ++c)
    if (!ReadUvCsv(args.uv_paths[c], {}, &cameras[c], &error)) {
      std::cerr << "dltsync " << cmd << ": " << error << "\n";
      return 1;
    }
  if (!WriteFileAtomically(args.out_path, FormatXyptsCsv(cameras, tool, heights), &error)) {
    std::cerr << "dltsync " << cmd << ": " << error << "\n";
    return 1;
  }
  std::cout << args.out_path << ": " << args.uv_paths.size() << " cameras, a row per frame from frame 0\n";
  return 0;
}

}  // namespace

CommandRunner AddImportCommand(CLI::App* app) {
  auto args = std::make_shared<ImportArgs>();
  app->require_subcommand(1);
  args->xypts = app->add_subcommand("xypts", "a DLTdv/Argus xypts CSV: one cam<N>_uv.csv per camera");
  args->xypts->add_option("file", args->input, "the xypts CSV")->required();
  AddConventionOptions(args->xypts, &args->convention, &args->heights);
  args->xypts->add_option("--fps", args->fps, "frame rate: frame k is at k / fps")->required()->check(kPositive);
  args->xypts->add_option("--out-dir", args->out_dir, "directory for cam<N>_uv.csv")->required();
  args->openpose = app->add_subcommand("openpose", "a folder of OpenPose/Pose2Sim *_keypoints.json: one UV CSV");
  args->openpose->add_option("dir", args->input, "the folder of one camera's keypoint files")->required();
  args->openpose->add_option("--fps", args->fps, "frame rate: frame k is at k / fps")->required()->check(kPositive);
  args->openpose->add_option("--out", args->out_path, "UV CSV to write")->required();
  args->openpose->add_option("--min-confidence", args->min_confidence, "leave out keypoints below this")
      ->default_val(0.3);
  args->openpose->add_option("--model", args->model, "keypoint names: body25 or body25b (Pose2Sim)")
      ->check(CLI::IsMember({"body25", "body25b"}))
      ->default_val("body25");
  return [args] { return args->xypts->parsed() ? ImportXypts(*args) : ImportOpenPose(*args); };
}

CommandRunner AddExportCommand(CLI::App* app) {
  auto args = std::make_shared<ExportArgs>();
  app->require_subcommand(1);
  CLI::App* xypts = app->add_subcommand("xypts", "our digitised CSVs as one DLTdv/Argus xypts CSV");
  xypts->add_option("--uv", args->uv_paths, "digitised CSV of one camera; repeat per camera, in order")
      ->required()
      ->type_name("UV.csv");
  xypts->add_option("--convention", args->convention, "dltdv8, dltdv7 or argus (as import xypts)")
      ->check(CLI::IsMember({"dltdv7", "dltdv8", "argus"}))
      ->default_val("dltdv8");
  xypts->add_option("--height", args->heights, "image height(s), px, for dltdv7 and argus");
  xypts->add_option("--out", args->out_path, "the xypts CSV to write (DLTdv: NAMExypts.csv)")->required();
  return [args] { return ExportXypts(*args); };
}

}  // namespace dltsync
