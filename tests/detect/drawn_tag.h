// Tags drawn from their family's own patterns, for the detector's tests.
#pragma once

#include <vector>

#include "dltsync/core/image.h"
#include "dltsync/markers/tag_family.h"

namespace dltsync::testing {

// Draws tag id's whole pattern (its white border included) with its top-left
// corner at (u0, v0), cell_px pixels a cell, over whatever is there: its
// black cells at grey level `black`, its white ones at `white`.
inline void DrawTag(const TagFamily& family, int id, int u0, int v0, int cell_px, GrayImage* image,
                    unsigned char black = 0, unsigned char white = 255) {
  int total = 0, at_border = 0;
  const std::vector<unsigned char> cells = family.Pattern(id, &total, &at_border);
  for (int r = 0; r < total * cell_px; ++r)
    for (int c = 0; c < total * cell_px; ++c)
      image->pixels[static_cast<size_t>(v0 + r) * image->width + u0 + c] =
          cells[static_cast<size_t>(r / cell_px) * total + c / cell_px] ? white : black;
}

}  // namespace dltsync::testing
