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
  int total = 0, at_border = 0;
  family.Pattern(first, &total, &at_border);
  const double cell_mm = args.size_mm / at_border;
  const double plate_mm = cell_mm * total;
  // A4 pages (or larger, one tag each, when a tag does not fit on A4).
  const double margin = 12.0, label_h = 7.0, gap = 8.0;
  const double page_w = std::max(210.0, plate_mm + 2 * margin);
  const double page_h = std::max(297.0, plate_mm + label_h + 2 * margin + 6);
  const int columns = std::max(1, static_cast<int>((page_w - 2 * margin + gap) / (plate_mm + gap)));
  const int rows_per_page = std::max(1, static_cast<int>((page_h - 2 * margin - 6 + gap) / (plate_mm + label_h + gap)));
  const int count = last - first + 1;
  const int per_page = columns * rows_per_page;
  const int pages = (count + per_page - 1) / per_page;
  const std::filesystem::path out(args.out_path);
  std::vector<std::string> written;
  char buf[512];
  for (int page = 0; page < pages; ++page) {
    std::string svg;
    std::snprintf(buf, sizeof buf,
                  "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                  "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.3fmm\" height=\"%.3fmm\" viewBox=\"0 0 %.3f "
                  "%.3f\">\n<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
                  page_w, page_h, page_w, page_h);
    svg += buf;
    std::snprintf(buf, sizeof buf,
                  "<text x=\"%.1f\" y=\"%.1f\" font-family=\"sans-serif\" font-size=\"3.5\">dltsync tags: %s, "
                  "black square %.1f mm (print at 100%%, then measure it); page %d of %d</text>\n",
                  margin, margin - 4, args.family.c_str(), args.size_mm, page + 1, pages);
    svg += buf;
    for (int k = page * per_page; k < std::min(count, (page + 1) * per_page); ++k) {
      const int id = first + k, slot = k - page * per_page;
      const std::vector<unsigned char> cells = family.Pattern(id, &total, &at_border);
      const double x0 = margin + (slot % columns) * (plate_mm + gap);
      const double y0 = margin + 6 + (slot / columns) * (plate_mm + label_h + gap);
      // A thin grey outline shows where to cut, outside the white margin.
      std::snprintf(buf, sizeof buf,
                    "<g id=\"tag%d\"><rect x=\"%.3f\" y=\"%.3f\" width=\"%.3f\" height=\"%.3f\" fill=\"none\" "
                    "stroke=\"#bbb\" stroke-width=\"0.2\"/>\n",
                    id, x0, y0, plate_mm, plate_mm);
      svg += buf;
      for (int r = 0; r < total; ++r)
        for (int c = 0; c < total; ++c)
          if (cells[static_cast<size_t>(r) * total + c] == 0) {
            // Cells overlap by a hair so that no white seams show when printed.
            std::snprintf(buf, sizeof buf, "<rect x=\"%.4f\" y=\"%.4f\" width=\"%.4f\" height=\"%.4f\"/>\n",
                          x0 + c * cell_mm, y0 + r * cell_mm, cell_mm + 0.01, cell_mm + 0.01);
            svg += buf;
          }
      std::snprintf(buf, sizeof buf,
                    "<text x=\"%.3f\" y=\"%.3f\" font-family=\"sans-serif\" font-size=\"3.2\">tag%d  (%s, %.1f "
                    "mm)</text></g>\n",
                    x0, y0 + plate_mm + 4.5, id, args.family.c_str(), args.size_mm);
      svg += buf;
    }
    svg += "</svg>\n";
    const std::string path =
        pages == 1 ? args.out_path
                   : (out.parent_path() / (out.stem().string() + "-" + std::to_string(page + 1) + ".svg")).string();
    std::string error;
    if (!WriteFileAtomically(path, svg, &error)) {
      std::cerr << "dltsync tags: " << error << "\n";
      for (const auto& w : written) std::filesystem::remove(w);
      return 1;
    }
    written.push_back(path);
  }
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
