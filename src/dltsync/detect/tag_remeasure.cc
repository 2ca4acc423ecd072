#include "dltsync/detect/tag_remeasure.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <span>

#include "dltsync/detect/image_line.h"
#include "dltsync/detect/tag_homography.h"

namespace dltsync {
namespace {

// Rows (or columns) used per edge at most: enough for a line to a few
// hundredths of a pixel, and a large tag costs no more than a small one.
constexpr int kMaxRowsPerEdge = 40;

// Bilinear grey level at (u, v); false outside the image's pixel centres.
bool Bilinear(const GrayView& image, const Eigen::Vector2d& p, double* value) {
  if (!(p.x() >= 0 && p.y() >= 0 && p.x() <= image.width - 1 && p.y() <= image.height - 1)) return false;
  const int u = std::min(static_cast<int>(p.x()), image.width - 2),
            v = std::min(static_cast<int>(p.y()), image.height - 2);
  const double fu = p.x() - u, fv = p.y() - v;
  const double top = (1 - fu) * image.at(u, v) + fu * image.at(u + 1, v);
  const double bottom = (1 - fu) * image.at(u, v + 1) + fu * image.at(u + 1, v + 1);
  *value = (1 - fv) * top + fv * bottom;
  return true;
}

// The zeroth and first moments, over [lo, hi], of w linear between its
// samples w[i] at i (i in [0, n)). A whole segment [i, i + 1] adds
// (w_i + w_i+1) / 2 and w_i (i / 2 + 1 / 6) + w_i+1 (i / 2 + 1 / 3); the
// two cut at lo and hi are integrated over their parts. The segments are
// added in their order, the cut ones first and last: a loop over the whole
// ones without a test in it (this runs twice for every crossing measured).
void Moments(const double* w, int n, double lo, double hi, double* m0, double* m1) {
  double s0 = 0, s1 = 0;  // in registers: w may alias *m0 and *m1
  const auto add_part = [&](int i) {
    const double u = std::max(lo, static_cast<double>(i)), v = std::min(hi, i + 1.0);
    if (u >= v) return;
    const double beta = w[i + 1] - w[i], alpha = w[i] - beta * i;  // w(x) = alpha + beta x
    s0 += alpha * (v - u) + beta * (v * v - u * u) / 2;
    s1 += alpha * (v * v - u * u) / 2 + beta * (v * v * v - u * u * u) / 3;
  };
  int i = std::max(0, static_cast<int>(std::floor(lo)));
  if (i + 1 < n && i < hi && i < lo) add_part(i++);
  for (; i + 1 < n && i + 1 <= hi; ++i) {
    s0 += 0.5 * (w[i] + w[i + 1]);
    s1 += w[i] * (0.5 * i + 1.0 / 6) + w[i + 1] * (0.5 * i + 1.0 / 3);
  }
  if (i + 1 < n && i < hi) add_part(i);
  *m0 = s0;
  *m1 = s1;
}

// The edge's crossing of one pixel row (or column), from the pixels
// pixel(x) across it: x of the crossing, predicted at `guess` and searched
// within `search` of it, the centroid's window `half` each side (both in
// pixels along the row); sign +1 where the outside is towards larger x.
// False where the window leaves the image, no step shows, or g is still
// rising at the end of the search (the edge may lie beyond it).
template <typename Pixel>
bool RowCrossing(const Pixel& pixel, int limit, double guess, int sign, double search, double half, double min_step,
                 double* x_out) {
  const int first = static_cast<int>(std::floor(guess - search - half)) - 1;
  const int n = static_cast<int>(std::ceil(guess + search + half)) + 2 - first;
  constexpr int kMaxSamples = 64;
  if (first < 0 || first + n > limit || n > kMaxSamples) return false;
  // g[i] = sign (I(first + i + 1) - I(first + i)), at x = first + i + 1/2.
  double g[kMaxSamples];
  int previous = pixel(first);
  for (int i = 0; i + 1 < n; ++i) {
    const int next = pixel(first + i + 1);
    g[i] = sign * (next - previous);
    previous = next;
  }
  const double at_guess = guess - first - 0.5;  // in g's index
  const int lo = static_cast<int>(std::ceil(at_guess - search)), hi = static_cast<int>(std::floor(at_guess + search));
  int peak = lo;
  for (int i = lo; i <= hi; ++i)
    if (g[i] > g[peak]) peak = i;
  // A peak at the end of the search must still be the profile's local
  // maximum (the samples go on beyond it), else the edge lies further out.
  if (g[peak] < min_step || g[peak - 1] > g[peak] || g[peak + 1] > g[peak]) return false;
  double w[kMaxSamples];
  for (int i = 0; i + 1 < n; ++i) w[i] = std::max(g[i], 0.0);
  // A few steps of a mean shift from the peak: the window ends up centred
  // on its own centroid.
  double centre = peak;
  for (int iteration = 0; iteration < 2; ++iteration) {
    double m0 = 0, m1 = 0;
    Moments(w, n - 1, centre - half, centre + half, &m0, &m1);
    if (!(m0 > 0)) return false;
    centre = m1 / m0;
  }
  if (std::abs(centre - peak) > half) return false;
  *x_out = first + 0.5 + centre;
  return true;
}

// Total least squares line through the points; *rms: their distances'.
ImageLine FitLine(std::span<const Eigen::Vector2d> points, double* rms) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  double sxx = 0, sxy = 0, syy = 0;
  for (const Eigen::Vector2d& p : points) {
    const Eigen::Vector2d d = p - mean;
    sxx += d.x() * d.x(), sxy += d.x() * d.y(), syy += d.y() * d.y();
  }
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  const ImageLine line{mean, Eigen::Vector2d(std::cos(angle), std::sin(angle))};
  const Eigen::Vector2d normal(-line.direction.y(), line.direction.x());
  double sum_sq = 0;
  for (const Eigen::Vector2d& p : points) sum_sq += std::pow((p - mean).dot(normal), 2);
  *rms = std::sqrt(sum_sq / static_cast<double>(points.size()));
  return line;
}

// The edge from a to b (of a square whose inside is towards `inside`),
// measured within search_px of the segment: its crossings of the pixel rows
// (a steep edge) or columns between 0.15 and 0.85 of the way along.
bool MeasureEdge(const GrayView& image, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                 const Eigen::Vector2d& inside, double search_px, double half_window_px,
                 const RemeasureOptions& options, ImageLine* line) {
  const Eigen::Vector2d d = b - a;
  const bool steep = std::abs(d.y()) > std::abs(d.x());
  const int along = steep ? 1 : 0, across = 1 - along;
  Eigen::Vector2d outward = Eigen::Vector2d(-d.y(), d.x()).normalized();
  if (outward.dot(a - inside) < 0) outward = -outward;
  const double cosine = std::abs(outward[across]);  // at least 1/sqrt(2)
  const int sign = outward[across] > 0 ? 1 : -1;
  const int limit_along = steep ? image.height : image.width, limit_across = steep ? image.width : image.height;
  const double lo = std::min(a[along], b[along]), hi = std::max(a[along], b[along]);
  const int s0 = static_cast<int>(std::ceil(lo + 0.15 * (hi - lo))),
            s1 = static_cast<int>(std::floor(hi - 0.15 * (hi - lo)));
  const int stride = std::max(1, (s1 - s0 + 1 + kMaxRowsPerEdge - 1) / kMaxRowsPerEdge);
  int samples = 0;
  // At most kMaxRowsPerEdge of them (the stride's), on the stack: this runs
  // for every edge of every tracked tag in every frame.
  std::array<Eigen::Vector2d, kMaxRowsPerEdge> crossings;
  size_t found = 0;
  for (int s = s0; s <= s1; s += stride) {
    ++samples;
    if (s < 0 || s >= limit_along) continue;
    const double guess = a[across] + (s - a[along]) * d[across] / d[along];
    // Along a row (a steep edge) or down a column: one instantiation each,
    // not a test per pixel.
    const auto crossing = [&](const auto& pixel, double* x) {
      return RowCrossing(pixel, limit_across, guess, sign, search_px / cosine, half_window_px / cosine,
                         options.min_step, x);
    };
    double x = 0;
    if (steep ? !crossing([&](int u) -> int { return image.at(u, s); }, &x)
              : !crossing([&](int v) -> int { return image.at(s, v); }, &x))
      continue;
    Eigen::Vector2d& c = crossings[found++];
    c[along] = s, c[across] = x;
  }
  const size_t needed = std::max<size_t>(options.min_samples_per_edge, (2 * samples + 2) / 3);
  if (samples < options.min_samples_per_edge) return false;
  if (found < needed) return false;
  double rms = 0;
  *line = FitLine({crossings.data(), found}, &rms);
  // One trim: an occluded stretch or a neighbouring step.
  const Eigen::Vector2d normal(-line->direction.y(), line->direction.x());
  std::array<Eigen::Vector2d, kMaxRowsPerEdge> kept;
  size_t kept_count = 0;
  for (size_t i = 0; i < found; ++i)
    if (std::abs((crossings[i] - line->point).dot(normal)) <= std::max(0.5, 2.5 * rms))
      kept[kept_count++] = crossings[i];
  if (kept_count < needed) return false;
  *line = FitLine({kept.data(), kept_count}, &rms);
  return rms <= options.max_edge_rms_px;
}

// The square's corners from its four edges measured about `corners`.
bool MeasureSquare(const GrayView& image, const std::array<Eigen::Vector2d, 4>& corners, double search_px,
                   double half_window_px, const RemeasureOptions& options, std::array<Eigen::Vector2d, 4>* measured) {
  const Eigen::Vector2d inside = 0.25 * (corners[0] + corners[1] + corners[2] + corners[3]);
  ImageLine lines[4];
  for (int k = 0; k < 4; ++k)
    if (!MeasureEdge(image, corners[k], corners[(k + 1) % 4], inside, search_px, half_window_px, options, &lines[k]))
      return false;
  for (int k = 0; k < 4; ++k) {
    (*measured)[k] = Intersect(lines[(k + 3) % 4], lines[k]);
    if (!(*measured)[k].allFinite()) return false;
  }
  return true;
}

}  // namespace

TagPattern PatternOf(const TagFamily& family, int id) {
  TagPattern p;
  p.id = id;
  p.cells = family.Pattern(id, &p.total_width, &p.width_at_border);
  p.black_border_outermost = p.total_width == p.width_at_border + 2 && p.width_at_border >= 3;
  for (int r = 0; r < p.total_width && p.black_border_outermost; ++r)
    for (int c = 0; c < p.total_width; ++c) {
      const int ring = std::min({r, c, p.total_width - 1 - r, p.total_width - 1 - c});
      const bool white = p.cells[static_cast<size_t>(r) * p.total_width + c] >= 128;
      if ((ring == 0 && !white) || (ring == 1 && white)) p.black_border_outermost = false;
    }
  return p;
}

namespace {

struct CellCheck {
  int errors = 0;       // cells on the wrong side of the threshold
  int data_errors = 0;  // of them data bits
  double decision_margin = 0;
};

// The bit check of the header, over the black-bordered square's cells.
bool CheckCells(const GrayView& image, const std::array<Eigen::Vector2d, 4>& corners, const TagPattern& pattern,
                CellCheck* check) {
  const Eigen::Matrix3d h = TagToImage(corners);
  const int n = pattern.width_at_border, first = (pattern.total_width - n) / 2;
  const double cell = 2.0 / n;
  struct Cell {
    double level;
    Eigen::Vector3d where;  // (1, x, y) in the tag plane
    bool white, data;
  };
  std::vector<Cell> cells;  // one allocation: this runs for every tracked tag in every frame
  cells.reserve(static_cast<size_t>(n) * n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double x = -1 + (c + 0.5) * cell, y = -1 + (r + 0.5) * cell;
      double value = 0;
      if (!Bilinear(image, MapPoint(h, x, y), &value)) return false;
      cells.push_back({value, Eigen::Vector3d(1, x, y),
                       pattern.cells[static_cast<size_t>(first + r) * pattern.total_width + first + c] >= 128,
                       r > 0 && c > 0 && r < n - 1 && c < n - 1});
    }
  // White and black planes, a + b x + c y, each from its own cells.
  const auto plane = [&](bool of_white) {
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    for (const Cell& k : cells)
      if (k.white == of_white) normal += k.where * k.where.transpose(), rhs += k.level * k.where;
    return Eigen::Vector3d(normal.ldlt().solve(rhs));
  };
  const Eigen::Vector3d white_plane = plane(true), black_plane = plane(false);
  double white_margin = 0, black_margin = 0;
  int white_bits = 0, black_bits = 0;
  check->errors = check->data_errors = 0;
  for (const Cell& k : cells) {
    const double above = k.level - 0.5 * (white_plane + black_plane).dot(k.where);
    const bool wrong = (above > 0) != k.white;
    check->errors += wrong;
    if (!k.data) continue;
    check->data_errors += wrong;
    if (k.white)
      white_margin += above, ++white_bits;
    else
      black_margin -= above, ++black_bits;
  }
  if (white_bits == 0 || black_bits == 0) return false;
  check->decision_margin = std::min(white_margin / white_bits, black_margin / black_bits);
  return true;
}

}  // namespace

bool RemeasureTag(const GrayView& image, const std::array<Eigen::Vector2d, 4>& predicted_corners,
                  const TagPattern& pattern, const RemeasureOptions& options, TagDetection* out) {
  if (image.data == nullptr || !pattern.black_border_outermost) return false;
  double shortest = INFINITY;
  for (int k = 0; k < 4; ++k)
    shortest = std::min(shortest, (predicted_corners[(k + 1) % 4] - predicted_corners[k]).norm());
  const double search_px = std::min({options.search_px, 0.9 * shortest / pattern.width_at_border, 12.0});
  if (!(search_px >= 1.0)) return false;
  const double half_window_px = std::clamp(0.8 * shortest / pattern.width_at_border, 1.5, 4.0);
  std::array<Eigen::Vector2d, 4> corners;
  if (!MeasureSquare(image, predicted_corners, search_px, half_window_px, options, &corners)) return false;
  CellCheck check;
  if (!CheckCells(image, corners, pattern, &check) || check.errors > options.max_bit_errors ||
      check.decision_margin < options.min_decision_margin)
    return false;
  TagDetection d;
  d.id = pattern.id;
  d.corners_px = corners;
  d.centre_px = Intersect({corners[0], corners[2] - corners[0]}, {corners[1], corners[3] - corners[1]});
  for (int k = 0; k < 4; ++k) d.size_px += 0.25 * (corners[(k + 1) % 4] - corners[k]).norm();
  d.hamming = check.data_errors;
  d.decision_margin = check.decision_margin;
  *out = d;
  return true;
}

}  // namespace dltsync
