// Sub-pixel refinement of a dark square on a light margin (a tag's black
// border) from the pixels alone, by area coverage.
//
// On every row (for a steep edge) or column crossing one of the square's
// edges, away from its corners, the grey levels I_i of a window of pixels
// across the edge integrate to the edge's crossing:
//     x_edge = x_first - 1/2 + sum_i c_i,  c_i = (I_i - I_in) / (I_out - I_in)
// (c_i: the outside's share of pixel i; written for the outside on the low
// side), exact for an area-sampled straight step and unchanged by any blur
// that keeps grey levels within the window. I_out, I_in: the medians over the
// edge of the window's end pixels (the light margin and the dark border, each
// one cell wide, so the window spans 0.75 cell each side). A line fitted to
// the crossings (least squares) is the edge; the corners are adjacent edges'
// intersections, and the centre the diagonals' intersection: the image of
// the square's centre under the homography that maps the square onto its
// corners. Units: pixels, OpenCV convention (0 at the first pixel's centre).
#pragma once

#include <Eigen/Core>
#include <array>

#include "dltsync/core/image.h"

namespace dltsync {

struct EdgeRefineOptions {
  double min_contrast = 30.0;     // I_out - I_in, grey levels
  double max_line_rms_px = 0.3;   // crossings' scatter about their line: more is an occluded or curved edge
  double max_shift_cells = 0.25;  // the refined corners stay this close to the given ones
  int min_crossings = 4;          // per edge
  // Smaller cells leave no pure pixels at the window's ends once the image
  // is blurred (optics, JPEG, H.264): such tags keep their given corners.
  double min_cell_px = 3.0;
};

struct SquareRefinement {
  std::array<Eigen::Vector2d, 4> corners_px;
  Eigen::Vector2d centre_px;
};

// corners: the square's corners in order around it (either sense), to within
// a quarter cell; cells_across: cells across the dark square (the light
// margin is one cell wide). False, leaving *out unset, when an edge is not
// a clean straight step (occluded, at the image border, too faint or small).
bool RefineSquareByEdgeCoverage(const GrayView& image, const std::array<Eigen::Vector2d, 4>& corners, int cells_across,
                                const EdgeRefineOptions& options, SquareRefinement* out);

}  // namespace dltsync
