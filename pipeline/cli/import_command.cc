// dltsync import xypts XYPTS.csv --height H[,H2...] --fps F --out-dir DIR
// dltsync import openpose KEYPOINT_DIR --fps F --out UV.csv
// Digitised data from other tools into dltsync's CSV (interface.md), so that
// points digitised by hand (DLTdv, Argus) or by pose estimation (OpenPose,
// Pose2Sim) can be synchronised.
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
  double fps = 0.0;
  std::string out_dir;
  std::string out_path;
  double min_confidence = 0.3;
  std::string model = "body25";
  CLI::App* xypts = nullptr;
  CLI::App* openpose = nullptr;
};

int RunImport(const ImportArgs& args) {
  std::string error;
  if (args.xypts->parsed()) {
    std::vector<double> heights;
    if (!ParseHeights(args.heights, &heights)) {
      std::cerr << "dltsync import xypts: --height '" << args.heights << "': expected image heights in px\n";
      return 2;
    }
    std::vector<std::vector<DigitisedRow>> rows;
    if (!ReadXyptsCsv(args.input, heights, args.fps, &rows, &error)) {
      std::cerr << "dltsync import xypts: " << error << "\n";
      return 1;
    }
    std::filesystem::create_directories(args.out_dir);
    for (size_t c = 0; c < rows.size(); ++c) {
      const std::string path =
          (std::filesystem::path(args.out_dir) / ("cam" + std::to_string(c + 1) + "_uv.csv")).string();
      if (!WriteFileAtomically(path, FormatUvCsv(rows[c]), &error)) {
        std::cerr << "dltsync import xypts: " << error << "\n";
        return 1;
      }
      std::cout << path << ": " << rows[c].size() << " points\n";
    }
    return 0;
  }
  std::vector<DigitisedRow> rows;
  if (!ReadOpenPoseDirectory(args.input, args.fps, args.min_confidence,
                             args.model == "body25b" ? Body25bNames() : Body25Names(), &rows, &error)) {
    std::cerr << "dltsync import openpose: " << error << "\n";
    return 1;
  }
  if (!WriteFileAtomically(args.out_path, FormatUvCsv(rows), &error)) {
    std::cerr << "dltsync import openpose: " << error << "\n";
    return 1;
  }
  std::cout << args.out_path << ": " << rows.size() << " keypoints\n";
  return 0;
}

}  // namespace

CommandRunner AddImportCommand(CLI::App* app) {
  auto args = std::make_shared<ImportArgs>();
  app->require_subcommand(1);
  args->xypts = app->add_subcommand("xypts", "a DLTdv/Argus xypts CSV: one cam<N>_uv.csv per camera");
  args->xypts->add_option("file", args->input, "the xypts CSV")->required();
  args->xypts->add_option("--height", args->heights, "image height(s), px, for DLTdv's bottom-left origin")->required();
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
  return [args] { return RunImport(*args); };
}

}  // namespace dltsync
