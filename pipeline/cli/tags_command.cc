// dltsync tags --ids A:B --size-mm S --out SHEET.svg|SHEET.pdf
// Printable sheets of AprilTags at true size (markers/tag_sheet.h): one SVG a
// page, or one PDF of every page; print at 100% / "actual size".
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

// The PDF whole in one file; the SVG a file a page (SHEET-1.svg, ... when
// there are several). Nothing is left behind when one of them fails.
bool WriteSheets(const TagFamily& family, const TagSheetPlan& plan, const std::string& out_path, bool pdf,
                 std::vector<std::string>* written, std::string* error) {
  std::vector<std::string> documents(1);
  if (pdf) {
    if (!FormatTagSheetsPdf(family, plan, &documents[0], error)) return false;
  } else {
    documents = FormatTagSheetsSvg(family, plan);
  }
  const std::filesystem::path out(out_path);
  for (size_t page = 0; page < documents.size(); ++page) {
    const std::string path =
        documents.size() == 1
            ? out_path
            : (out.parent_path() / (out.stem().string() + "-" + std::to_string(page + 1) + ".svg")).string();
    if (!WriteFileAtomically(path, documents[page], error)) {
      for (const auto& w : *written) std::filesystem::remove(w);
      written->clear();
      return false;
    }
    written->push_back(path);
  }
  return true;
}

int RunTags(const TagsArgs& args) {
  int first = 0, last = 0;
  if (!ParseFrameRange(args.ids, &first, &last)) {
    std::cerr << "dltsync tags: --ids '" << args.ids << "': expected A:B with 0 <= A <= B\n";
    return 2;
  }
  const std::string extension = std::filesystem::path(args.out_path).extension().string();
  if (extension != ".svg" && extension != ".pdf") {
    std::cerr << "dltsync tags: --out " << args.out_path << ": write .pdf (every page in one file) or .svg "
              << "(one file a page)\n";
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
  const TagSheetPlan plan = PlanTagSheets(family, first, last, args.size_mm);
  std::vector<std::string> written;
  std::string error;
  if (!WriteSheets(family, plan, args.out_path, extension == ".pdf", &written, &error)) {
    std::cerr << "dltsync tags: " << error << "\n";
    return 1;
  }
  std::printf("%d tags of %.1f mm on %zu page(s) of %.0f x %.0f mm:", last - first + 1, args.size_mm, plan.pages.size(),
              plan.page_w_mm, plan.page_h_mm);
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
  app->add_option("--out", args->out_path, "sheet to write: .pdf (every page in one file) or .svg (one file a page)")
      ->required();
  app->add_option("--family", args->family, "AprilTag family")->default_val("tag36h11");
  return [args] { return RunTags(*args); };
}

}  // namespace dltsync
