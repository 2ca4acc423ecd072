#include "dltsync/markers/tag_sheet.h"

#include <algorithm>
#include <cstdio>

#include "dltsync/core/check.h"

namespace dltsync {
namespace {
constexpr double kLabelMm = 7.0, kGapMm = 8.0, kHeaderMm = 6.0;
}  // namespace

TagSheetPlan PlanTagSheets(const TagFamily& family, int first, int last, double size_mm) {
  DLTSYNC_CHECK(family.ok() && first >= 0 && first <= last && last < family.num_codes()) << first << ":" << last;
  int total = 0, at_border = 0;
  family.Pattern(first, &total, &at_border);
  TagSheetPlan plan;
  plan.family = family.name();
  plan.size_mm = size_mm;
  plan.cell_mm = size_mm / at_border;
  plan.cells = total;
  plan.plate_mm = plan.cell_mm * total;
  const double m = plan.margin_mm;
  plan.page_w_mm = std::max(210.0, plan.plate_mm + 2 * m);
  plan.page_h_mm = std::max(297.0, plan.plate_mm + kLabelMm + 2 * m + kHeaderMm);
  const int columns = std::max(1, static_cast<int>((plan.page_w_mm - 2 * m + kGapMm) / (plan.plate_mm + kGapMm)));
  const int rows = std::max(
      1, static_cast<int>((plan.page_h_mm - 2 * m - kHeaderMm + kGapMm) / (plan.plate_mm + kLabelMm + kGapMm)));
  const int per_page = columns * rows;
  for (int k = 0; k <= last - first; ++k) {
    const int slot = k % per_page;
    if (slot == 0) plan.pages.emplace_back();
    plan.pages.back().push_back({first + k, m + (slot % columns) * (plan.plate_mm + kGapMm),
                                 m + kHeaderMm + (slot / columns) * (plan.plate_mm + kLabelMm + kGapMm)});
  }
  return plan;
}

std::string TagSheetHeader(const TagSheetPlan& plan, int page) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "dltsync tags: %s, black square %.1f mm (print at 100%%, then measure it); page %d of %zu",
                plan.family.c_str(), plan.size_mm, page + 1, plan.pages.size());
  return buf;
}

std::string TagLabel(const TagSheetPlan& plan, int id) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "tag%d  (%s, %.1f mm)", id, plan.family.c_str(), plan.size_mm);
  return buf;
}

std::vector<std::string> FormatTagSheetsSvg(const TagFamily& family, const TagSheetPlan& plan) {
  char buf[512];
  std::vector<std::string> sheets;
  for (size_t page = 0; page < plan.pages.size(); ++page) {
    std::string svg;
    std::snprintf(buf, sizeof buf,
                  "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                  "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.3fmm\" height=\"%.3fmm\" viewBox=\"0 0 %.3f "
                  "%.3f\">\n<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
                  plan.page_w_mm, plan.page_h_mm, plan.page_w_mm, plan.page_h_mm);
    svg += buf;
    std::snprintf(buf, sizeof buf,
                  "<text x=\"%.1f\" y=\"%.1f\" font-family=\"sans-serif\" font-size=\"3.5\">%s</text>\n",
                  plan.margin_mm, plan.margin_mm - 4, TagSheetHeader(plan, static_cast<int>(page)).c_str());
    svg += buf;
    for (const PlacedTag& tag : plan.pages[page]) {
      int total = 0, at_border = 0;
      const std::vector<unsigned char> cells = family.Pattern(tag.id, &total, &at_border);
      // A thin grey outline shows where to cut, outside the white margin.
      std::snprintf(buf, sizeof buf,
                    "<g id=\"tag%d\"><rect x=\"%.3f\" y=\"%.3f\" width=\"%.3f\" height=\"%.3f\" fill=\"none\" "
                    "stroke=\"#bbb\" stroke-width=\"0.2\"/>\n",
                    tag.id, tag.x_mm, tag.y_mm, plan.plate_mm, plan.plate_mm);
      svg += buf;
      for (int r = 0; r < total; ++r)
        for (int c = 0; c < total; ++c)
          if (cells[static_cast<size_t>(r) * total + c] == 0) {
            // Cells overlap by a hair so that no white seams show when printed.
            std::snprintf(buf, sizeof buf, "<rect x=\"%.4f\" y=\"%.4f\" width=\"%.4f\" height=\"%.4f\"/>\n",
                          tag.x_mm + c * plan.cell_mm, tag.y_mm + r * plan.cell_mm, plan.cell_mm + 0.01,
                          plan.cell_mm + 0.01);
            svg += buf;
          }
      std::snprintf(buf, sizeof buf,
                    "<text x=\"%.3f\" y=\"%.3f\" font-family=\"sans-serif\" font-size=\"3.2\">%s</text></g>\n",
                    tag.x_mm, tag.y_mm + plan.plate_mm + 4.5, TagLabel(plan, tag.id).c_str());
      svg += buf;
    }
    svg += "</svg>\n";
    sheets.push_back(std::move(svg));
  }
  return sheets;
}

}  // namespace dltsync
