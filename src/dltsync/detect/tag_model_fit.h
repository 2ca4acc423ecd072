// A tag's corners fitted to its pixels by a model of its whole printed
// pattern (--tag-centres model). The re-measure's crossings and the area
// coverage of edge_refine.h measure the black border's edges one at a time,
// and once a cell is under about 3 px across, or blurred, they take in the
// neighbouring cells' edges (the margin's outside, the data bits a cell in):
// a rendered tumble's 23 px H.264 tags are 0.044 px off at the median with
// them, 0.014 px with this (bench/results/accuracy_tag_model.md).
//
// Model. H maps the tag plane's square [-1, 1]^2 onto the black square's
// corners (tag_homography.h); the pattern's total_width^2 cells (the black
// square and its one-cell white margin), of side c = 2 / width_at_border,
// are W_rc = 0 (black) or 1 (white). A pixel at image point p sees
// q = H^-1(p). To first order about q, an edge x = x_j of the tag plane is
// a straight edge in the image, seen through the pixel's own square
// aperture and a Gaussian blur of image covariance S (optics, motion,
// codec): along the tag's x, the aperture is two boxes of widths |gx_u|
// and |gx_v| and the Gaussian's spread is sx = sqrt(gx^T S gx), gx the
// image gradient of q_x. The share of the pixel beyond the edge is the
// distribution function of their sum (ShareBeyond in the .cc: closed form
// in Phi and its integrals), F_x(x_j - q_x), and the pattern's value is
//     w(p) = sum_rc W_rc [F_x(x_c+1 - q_x) - F_x(x_c - q_x)]
//                        [F_y(y_r+1 - q_y) - F_y(y_r - q_y)],
//     x_j = y_j = -1 - c + j c,
// exact along the edges; within a blur of a corner, where the view shears
// the cells, the product is an approximation. Its grey level is
//     I(p) = B(q) + (A(q) - B(q)) w(p),
// A and B planes a + b x + c y in the tag plane (white and black under a
// light that varies across the tag). The pixels used are those the
// margin's outside (the background, unknown) reaches by under 0.2% at the
// selection blur: inside the black square and the margin's inner part.
//
// Fit. Levenberg-Marquardt over the 8 corner coordinates, the blur (log su,
// log sv and atanh rho of S = [su^2, rho su sv; rho su sv, sv^2]: no bound
// to cross, and a sharp image's S goes to 0) and the two planes (6), to the
// pixels' squared residuals, from the given corners (plus a starting
// shift) and the starting blur, until a step moves no corner by more than
// corner_tolerance_px.
// The derivatives are analytic but for q's by the corners (differences of
// the exact map), and leave out the aperture's and the spread's change with
// the corners (second order). Refused when the fit moves a corner by more
// than max_shift_cells of a cell, leaves the residual RMS above
// max_residual_of_contrast of the contrast (an occluded or wrong tag), the
// contrast below min_contrast, or a blur spread above max_blur_px (the
// tracker then keeps the re-measured or searched corners). Units: pixels,
// OpenCV convention (0 at the first pixel's centre); grey levels.
#pragma once

#include <Eigen/Core>
#include <array>

#include "dltsync/core/image.h"
#include "dltsync/detect/tag_remeasure.h"

namespace dltsync {

struct TagModelFitOptions {
  int max_iterations = 12;  // steps tried, taken or not
  // A step that moves no corner coordinate by more than this ends the
  // fit, unchecked: taken if it leaves the blur all but unmoved, else
  // not. On the rendered tumble (median centre error 0.013 px) 1e-3 to
  // 0.03 px gave the same errors, 0.1 px lost (p99 0.076 -> 0.086).
  double corner_tolerance_px = 0.01;
  // S at the start (a tracked tag's last fit's); the pixels used are chosen
  // at the larger of it and selection_blur_px each way.
  Eigen::Matrix2d starting_blur_px2 = 0.49 * Eigen::Matrix2d::Identity();
  // The corners the fit starts from, less the given ones (a tracked tag's
  // last fit's: the given corners' error changes little from frame to
  // frame, a still tag's not at all; with this and the blur, most of a
  // rendered tumble's fits take one step). The shift that refuses a fit is
  // measured from the given corners.
  std::array<Eigen::Vector2d, 4> starting_shift_px = ZeroCorners();
  double selection_blur_px = 0.7;
  double max_shift_cells = 0.25;
  double max_residual_of_contrast = 0.12;
  double min_contrast = 20.0;
  // S's largest spread, px: beyond it the Gaussian stands for a blur it is
  // not (a long motion blur is a box along the motion) and the centre
  // follows the mismatch. On the evaluation's 10 ms exposure trial (seed
  // 31, fast feet), fits up to any blur put cam2's offset +0.086 ms off,
  // refusing those above 1 px (4% of the fits, the fast tags) -0.002 ms.
  double max_blur_px = 1.0;
};

struct TagModelFit {
  std::array<Eigen::Vector2d, 4> corners_px;  // the black square's, in the given order
  Eigen::Vector2d centre_px;                  // H(0, 0)
  Eigen::Matrix2d blur_px2;                   // S, without the pixel's aperture
  double contrast = 0;                        // A - B at the centre
  double residual_rms = 0;                    // grey levels
};

// corners: the black square's, libapriltag's order (tag_homography.h), to
// within a quarter cell; pattern: the tag's (its black border outermost).
// False, *out unset, when the fit is refused (above) or the tag leaves the
// image.
bool FitTagModel(const GrayView& image, const std::array<Eigen::Vector2d, 4>& corners, const TagPattern& pattern,
                 const TagModelFitOptions& options, TagModelFit* out);

}  // namespace dltsync
