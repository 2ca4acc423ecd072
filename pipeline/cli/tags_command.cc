// dltsync tags --ids A:B --size-mm S --out SHEET.svg
// Printable sheets of AprilTags at true size: an SVG in millimetres (print at
// 100% / "actual size"), A4 columns, each tag's black-bordered square S mm
// across, its white margin one cell wide, and its id and edge length printed
// beside it. The tag pattern comes from libapriltag (apriltag_to_image).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "dltsync/io/atomic_file.h"
#include "dltsync/markers/tag_family.h"
#include "dltsync/markers/tag_sheet.h"
#include "pipeline/cli/commands.h"
#include "pipeline/cli/options.h"

namespace dltsync {
namespace {

struct TagsArgs {
  std::string ids;
  double size_mm = 0.0;
  std::string out_path;
  std::string family = "tag36h11";
};

int RunTags(const TagsArgs& args) {
  int first = 0, last = 0;
  if (!ParseFrameRange(args.ids, &first, &last)) {
    std::cerr << "dltsync tags: --ids '" << args.ids << "': expected A:B with 0 <= A <= B\n";
    return 2;
  }
  if (std::filesystem::path(args.out_path).extension() != ".svg") {
    std::cerr << "dltsync tags: --out " << args.out_path << ": only SVG sheets are written (.svg); "
              << "print them at 100% scale, or convert to PDF with a vector tool\n";
    return 2;
  }
  const TagFamily family(args.family);
  if (!family.ok()) {
    std::cerr << "dltsync tags: unknown family '" << args.family << "'\n";
    return 2;
  }
  if (last >= family.num_codes()) {
    std::cerr << "dltsync tags: " << args.family << " has ids 0 to " << family.num_codes() - 1 << "\n";
    return 2;
  }
  TagSheetLayout layout;
  const std::vector<std::string> sheets = FormatTagSheets(family, first, last, args.size_mm, &layout);
  const std::filesystem::path out(args.out_path);
  std::vector<std::string> written;
  for (size_t page = 0; page < sheets.size(); ++page) {
    const std::string path =
        sheets.size() == 1
            ? args.out_path
            : (out.parent_path() / (out.stem().string() + "-" + std::to_string(page + 1) + ".svg")).string();
    std::string error;
    if (!WriteFileAtomically(path, sheets[page], &error)) {
      std::cerr << "dltsync tags: " << error << "\n";
      for (const auto& w : written) std::filesystem::remove(w);
      return 1;
    }
    written.push_back(path);
  }
  const int count = last - first + 1;
  const int pages = layout.pages;
  const double page_w = layout.page_w_mm, page_h = layout.page_h_mm;
  std::printf("%d tags of %.1f mm on %d page(s) of %.0f x %.0f mm:", count, args.size_mm, pages, page_w, page_h);
  for (const auto& w : written) std::printf(" %s", w.c_str());
  std::printf("\n");
  return 0;
}

}  // namespace

CommandRunner AddTagsCommand(CLI::App* app) {
  auto args = std::make_shared<TagsArgs>();
  app->add_option("--ids", args->ids, "ids A:B, both included")->required();
  app->add_option("--size-mm", args->size_mm, "edge of the black-bordered square, mm (AprilTag's tag size)")
      ->required()
      ->check(CLI::Range(5.0, 1000.0));
  app->add_option("--out", args->out_path, "sheet to write (.svg)")->required();
  app->add_option("--family", args->family, "AprilTag family")->default_val("tag36h11");
  return [args] { return RunTags(*args); };
}

}  // namespace dltsync
