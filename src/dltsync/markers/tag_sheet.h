// Printable sheets of AprilTags at true size: SVG in millimetres (print at
// 100% / "actual size"), A4 pages (larger, one tag each, when a tag does not
// fit on A4) in columns, each tag's black-bordered square size_mm across,
// its white margin one cell wide, a thin grey cutting outline outside it,
// and its id and edge length printed beside it. The patterns are
// libapriltag's (TagFamily::Pattern).
#pragma once

#include <string>
#include <vector>

#include "dltsync/markers/tag_family.h"

namespace dltsync {

struct TagSheetLayout {
  double page_w_mm = 210.0, page_h_mm = 297.0;
  int pages = 0;
};

// One SVG document per page for ids [first, last] of family (which must be
// ok(), with last < num_codes()).
std::vector<std::string> FormatTagSheets(const TagFamily& family, int first, int last, double size_mm,
                                         TagSheetLayout* layout);

}  // namespace dltsync
