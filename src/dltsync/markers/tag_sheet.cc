#include "dltsync/markers/tag_sheet.h"

#include <algorithm>
#include <cstdio>

#include "dltsync/core/check.h"

namespace dltsync {

std::vector<std::string> FormatTagSheets(const TagFamily& family, int first, int last, double size_mm,
                                         TagSheetLayout* layout) {
  DLTSYNC_CHECK(family.ok() && first >= 0 && first <= last && last < family.num_codes()) << first << ":" << last;
  int total = 0, at_border = 0;
  family.Pattern(first, &total, &at_border);
  const double cell_mm = size_mm / at_border;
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
  char buf[512];
  layout->page_w_mm = page_w;
  layout->page_h_mm = page_h;
  layout->pages = pages;
  std::vector<std::string> sheets;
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
                  margin, margin - 4, family.name().c_str(), size_mm, page + 1, pages);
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
                    x0, y0 + plate_mm + 4.5, id, family.name().c_str(), size_mm);
      svg += buf;
    }
    svg += "</svg>\n";
    sheets.push_back(std::move(svg));
  }
  return sheets;
}

}  // namespace dltsync
