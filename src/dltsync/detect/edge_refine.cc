#include "dltsync/detect/edge_refine.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "dltsync/detect/image_line.h"

namespace dltsync {
namespace {

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The edge from a to b; `inside`: a point of the dark square.
bool MeasureEdge(const GrayView& image, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                 const Eigen::Vector2d& inside, double cell_px, const EdgeRefineOptions& options, ImageLine* line,
                 double* rms_px) {
  const Eigen::Vector2d d = b - a;
  const bool steep = std::abs(d.y()) > std::abs(d.x());  // crossings along rows
  const int along = steep ? 1 : 0, across = 1 - along;
  const int limit_across = steep ? image.width : image.height, limit_along = steep ? image.height : image.width;
  const auto pixel = [&](int x_across, int s_along) -> double {
    return steep ? image.at(x_across, s_along) : image.at(s_along, x_across);
  };
  const double half = 0.75 * cell_px;
  const double lo = std::min(a[along], b[along]), hi = std::max(a[along], b[along]);
  const double margin = 0.2 * (hi - lo) + 0.5 * cell_px;  // clear of the corners
  struct Window {
    int s, first, last;
    bool outside_low;
  };
  std::vector<Window> windows;
  std::vector<double> out_levels, in_levels;
  for (int s = static_cast<int>(std::ceil(lo + margin)); s <= static_cast<int>(std::floor(hi - margin)); ++s) {
    if (s < 0 || s >= limit_along) return false;
    const double guess = a[across] + (s - a[along]) / d[along] * d[across];
    const int first = static_cast<int>(std::lround(guess - half)), last = static_cast<int>(std::lround(guess + half));
    if (first < 0 || last >= limit_across || last - first < 2) return false;
    const bool outside_low = inside[across] > guess;
    windows.push_back({s, first, last, outside_low});
    out_levels.push_back(pixel(outside_low ? first : last, s));
    in_levels.push_back(pixel(outside_low ? last : first, s));
  }
  if (static_cast<int>(windows.size()) < options.min_crossings) return false;
  const double out_level = Median(out_levels), in_level = Median(in_levels);
  if (out_level - in_level < options.min_contrast) return false;
  const int n = static_cast<int>(windows.size());
  Eigen::MatrixXd m(n, 2);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    const Window& w = windows[i];
    double outside = 0.0;
    for (int x = w.first; x <= w.last; ++x)
      outside += (pixel(x, w.s) - in_level) / (out_level - in_level);  // unclamped: noise stays unbiased
    const double width = w.last - w.first + 1;
    m(i, 0) = 1.0, m(i, 1) = w.s;
    y(i) = w.first - 0.5 + (w.outside_low ? outside : width - outside);
  }
  // across = alpha + beta * along.
  const Eigen::Vector2d fit = m.colPivHouseholderQr().solve(y);
  *rms_px = std::sqrt((m * fit - y).squaredNorm() / n);
  line->point[along] = 0.0, line->point[across] = fit[0];
  line->direction[along] = 1.0, line->direction[across] = fit[1];
  line->direction.normalize();
  return true;
}

}  // namespace

bool RefineSquareByEdgeCoverage(const GrayView& image, const std::array<Eigen::Vector2d, 4>& corners, int cells_across,
                                const EdgeRefineOptions& options, SquareRefinement* out) {
  if (cells_across < 1 || image.data == nullptr) return false;
  const Eigen::Vector2d inside = 0.25 * (corners[0] + corners[1] + corners[2] + corners[3]);
  ImageLine lines[4];
  for (int k = 0; k < 4; ++k) {
    const double cell = (corners[(k + 1) % 4] - corners[k]).norm() / cells_across;
    if (cell < options.min_cell_px) return false;
    double rms = 0.0;
    if (!MeasureEdge(image, corners[k], corners[(k + 1) % 4], inside, cell, options, &lines[k], &rms) ||
        rms > options.max_line_rms_px)
      return false;
  }
  SquareRefinement r;
  for (int k = 0; k < 4; ++k) {
    r.corners_px[k] = Intersect(lines[(k + 3) % 4], lines[k]);
    const double cell =
        0.5 * ((corners[(k + 1) % 4] - corners[k]).norm() + (corners[(k + 3) % 4] - corners[k]).norm()) / cells_across;
    if (!r.corners_px[k].allFinite() || (r.corners_px[k] - corners[k]).norm() > options.max_shift_cells * cell)
      return false;
  }
  r.centre_px = Intersect({r.corners_px[0], r.corners_px[2] - r.corners_px[0]},
                          {r.corners_px[1], r.corners_px[3] - r.corners_px[1]});
  *out = r;
  return true;
}

}  // namespace dltsync
