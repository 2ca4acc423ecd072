// A known tag re-measured where it is predicted to be, without a search: the
// tracker's cheap path for a tag it followed into the last frame
// (detect/tag_tracker.h), where libapriltag would segment a whole region.
//
// Edges. Each predicted edge of the black-bordered square crosses the pixel
// rows (a steep edge) or columns; on each of them between 0.15 and 0.85 of
// the way along (clear of the corners), with I the pixels along the row
// and x increasing outwards, the step between neighbours
//     g(x + 1/2) = I(x + 1) - I(x)
// is positive from the dark border to the light margin. The edge's crossing
// is the centroid of max(g, 0) (linear between its samples) over a window
// centred on that centroid (two mean-shift steps from g's largest value
// within search_px of the prediction), 0.8 of a cell each side (1.5 to 4
// px): the first moment of a step's derivative is where an area-sampled
// step lies, wherever it falls between pixels, and the window stops short
// of the next cell's edges. A line is fitted to the crossings (total least
// squares, the worst trimmed once), and the corners are adjacent lines'
// intersections. The crossings are taken on every row, or on 16 spread
// along a longer edge.
//
// Check. The homography H that maps the tag plane's square [-1, 1]^2
// (x along the pattern's columns, y down its rows: libapriltag's corner
// order p0 = H(-1, 1), p1 = H(1, 1), p2 = H(1, -1), p3 = H(-1, -1)) onto
// the corners gives each cell of the black-bordered part (border and data
// bits) a grey level, bilinear at its centre (as libapriltag samples bits).
// White and black levels are each a plane a + b x + c y fitted to
// the cells the id's pattern says are white or black; the threshold is
// their mean. Cells on the wrong side are errors: at most max_bit_errors
// of them over border and data bits, and the data bits among them are the
// detection's hamming (as libapriltag's counts data bits); the decision margin
// is libapriltag's measure: the smaller of the mean (level - threshold)
// over white data bits and the mean (threshold - level) over black ones,
// grey levels. The centre is H(0, 0) (libapriltag's), the size the mean
// edge length. Units: pixels, OpenCV convention (0 at the first pixel's
// centre).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "dltsync/core/image.h"
#include "dltsync/detect/apriltag_detector.h"
#include "dltsync/markers/tag_family.h"

namespace dltsync {

// One id's printed pattern (markers/tag_family.h's Pattern): total_width^2
// cells row-major, 0 black and 255 white; the black-bordered square is the
// middle width_at_border cells. black_border_outermost: that square's
// border is the outermost dark ring, with one white cell around it
// (tag36h11, tag25h9, tag16h5), so its edges are what is measured; other
// families are not re-measured.
struct TagPattern {
  int id = 0;
  int total_width = 0;
  int width_at_border = 0;
  std::vector<unsigned char> cells;
  bool black_border_outermost = false;
};

TagPattern PatternOf(const TagFamily& family, int id);

struct RemeasureOptions {
  // How far along each edge's normal its crossing may lie from the
  // prediction (the tracker gives the track's prediction error); at most
  // 0.9 of a cell is searched, so that the next light-to-dark step
  // (a data bit or the background, a cell or more away) is not taken.
  double search_px = 2.0;
  int min_samples_per_edge = 6;
  double min_step = 8.0;          // grey levels: a sample's largest g, else dropped (occluded, faint)
  double max_edge_rms_px = 0.35;  // the crossings' scatter about their line
  int max_bit_errors = 2;
  double min_decision_margin = 15.0;
};

// True and *out set (id, corners in the prediction's order, centre,
// size_px, hamming = data bits in error, decision_margin) when the tag is found at
// the predicted corners and passes the check; false otherwise, *out unset.
bool RemeasureTag(const GrayView& image, const std::array<Eigen::Vector2d, 4>& predicted_corners,
                  const TagPattern& pattern, const RemeasureOptions& options, TagDetection* out);

}  // namespace dltsync
