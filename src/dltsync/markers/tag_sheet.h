// Printable sheets of AprilTags at true size, as SVG (one document a page, in
// millimetres) or PDF (every page in one file, through cairo): print at
// 100% / "actual size". A4 pages (larger, one tag each, when a tag does not
// fit on A4) in columns, each tag's black-bordered square size_mm across,
// its white margin one cell wide, a thin grey cutting outline outside it,
// and its id and edge length printed beside it. The patterns are
// libapriltag's (TagFamily::Pattern). Both formats draw one plan.
#pragma once

#include <string>
#include <vector>

#include "dltsync/markers/tag_family.h"

namespace dltsync {

struct PlacedTag {
  int id = 0;
  double x_mm = 0.0, y_mm = 0.0;  // the plate's top-left corner, from the page's top-left
};

struct TagSheetPlan {
  std::string family;
  double size_mm = 0.0;   // the black-bordered square's edge
  double cell_mm = 0.0;   // one cell of the pattern
  int cells = 0;          // cells across the plate (the square and its white margin)
  double plate_mm = 0.0;  // cells * cell_mm
  double page_w_mm = 210.0, page_h_mm = 297.0;
  double margin_mm = 12.0;
  std::vector<std::vector<PlacedTag>> pages;
};

// Where ids [first, last] of family go (family ok(), last < num_codes()).
TagSheetPlan PlanTagSheets(const TagFamily& family, int first, int last, double size_mm);

// The line printed at the top of page (0-based), and under each tag.
std::string TagSheetHeader(const TagSheetPlan& plan, int page);
std::string TagLabel(const TagSheetPlan& plan, int id);

// One SVG document per page.
std::vector<std::string> FormatTagSheetsSvg(const TagFamily& family, const TagSheetPlan& plan);

// One PDF document of every page; false with cairo's message if it fails.
bool FormatTagSheetsPdf(const TagFamily& family, const TagSheetPlan& plan, std::string* pdf, std::string* error);

}  // namespace dltsync
