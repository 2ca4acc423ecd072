#include "dltsync/detect/tag_model_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "dltsync/detect/tag_homography.h"

namespace dltsync {
namespace {

// The parameters: the corners (x, y each); the blur's log spreads along u
// and v and the atanh of its correlation (S = [su^2, rho su sv; rho su sv,
// sv^2], su = exp(tu), rho = tanh(r): no bound for a step to cross, and a
// sharp image's S goes to 0 as tu and tv fall, its gradient with them); the
// white plane's and the black plane's (a, b, c).
constexpr int kCorners = 8, kBlur = 8, kWhite = 11, kBlack = 14, kParams = 17;
using Params = Eigen::Matrix<double, kParams, 1>;
using Row = Eigen::Matrix<double, 1, kParams>;

constexpr int kMaxCells = 16;  // total_width at most (tag36h11: 10)
constexpr double kFarZ = 4.5;  // |z| beyond which Phi is 0 or 1 (to 3.4e-6)
constexpr double kOutsideShare = 0.002;
constexpr double kMinBlurPx = 0.02;
// The largest change of the blur's log spreads and correlation's atanh
// with which a last step, within the corners' tolerance, is taken
// unchecked.
constexpr double kBlurTolerance = 0.05;

struct Geometry {
  std::array<Eigen::Vector2d, 4> corners;
  Eigen::Matrix3d to_tag;  // H^-1
  Eigen::Matrix2d blur;    // S
  double correlation = 0;  // rho
};

Geometry GeometryOf(const Params& p) {
  Geometry g;
  for (int k = 0; k < 4; ++k) g.corners[k] = Eigen::Vector2d(p[2 * k], p[2 * k + 1]);
  g.to_tag = TagToImage(g.corners).inverse();
  const double su = std::exp(p[kBlur]), sv = std::exp(p[kBlur + 1]), rho = std::tanh(p[kBlur + 2]);
  g.blur << su * su, rho * su * sv, rho * su * sv, sv * sv;
  g.correlation = rho;
  return g;
}

// Where image point (u, v) falls in the tag plane, and the image gradients
// of its two coordinates (the rows of dq/dp).
Eigen::Vector2d ToTag(const Eigen::Matrix3d& to_tag, double u, double v, Eigen::Matrix2d* gradient) {
  const Eigen::Vector3d h = to_tag * Eigen::Vector3d(u, v, 1.0);
  const Eigen::Vector2d q = h.head<2>() / h.z();
  if (gradient) *gradient = (to_tag.topLeftCorner<2, 2>() - q * to_tag.block<1, 2>(2, 0)) / h.z();
  return q;
}

// The share of an edge's far side seen at signed distance d from it (tag
// units): the distribution function of Gaussian blur s plus the pixel's
// box, whose widths along the axis are a and b (its steps in u and in v).
// With both boxes (ShareBeyond merges one under half the spread into the
// Gaussian as its variance, and Terms then takes the first or no integral):
//     F(d) = s^2 / (a b) sum_k sign_k Psi2((d + c_k) / s),
// c_k = +-a/2 +-b/2 (sign_k + where both or neither are negative), Psi2 the
// normal distribution's second integral, Psi2(z) = ((z^2 + 1) Phi(z) +
// z phi(z)) / 2; dF/dd = s / (a b) sum sign_k Psi(z_k), Psi(z) = z Phi(z)
// + phi(z), and dF/ds = s / (a b) sum sign_k Phi(z_k).
struct EdgeShare {
  double f = 0, by_d = 0, by_s = 0;
};

// Phi(z) and phi(z) for |z| < kFarZ, from a table 1/32 apart by cubic
// Hermite interpolation (Phi' = phi, phi' = -z phi): within 1e-9 of
// erfc's and exp's, at a fifth of their cost (this runs for every edge
// near every pixel of every tag fitted, at every step of the fit).
struct NormalTable {
  static constexpr int kPerUnit = 32, kSize = static_cast<int>(2 * kFarZ * kPerUnit) + 2;
  double cdf[kSize], density[kSize];
  NormalTable() {
    for (int i = 0; i < kSize; ++i) {
      const double z = -kFarZ + static_cast<double>(i) / kPerUnit;
      cdf[i] = 0.5 * std::erfc(-z * M_SQRT1_2);
      density[i] = std::exp(-0.5 * z * z) * (0.5 * M_2_SQRTPI * M_SQRT1_2);
    }
  }
  void At(double z, double* phi_cdf, double* phi_density) const {
    const double x = (z + kFarZ) * kPerUnit;
    const int i = std::clamp(static_cast<int>(x), 0, kSize - 2);
    const double t = x - i, h = 1.0 / kPerUnit;
    const double z0 = -kFarZ + i * h, z1 = z0 + h;
    // Hermite basis on [0, 1].
    const double t2 = t * t, t3 = t2 * t;
    const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
    *phi_cdf = h00 * cdf[i] + h01 * cdf[i + 1] + h * (h10 * density[i] + h11 * density[i + 1]);
    *phi_density = h00 * density[i] + h01 * density[i + 1] - h * (h10 * z0 * density[i] + h11 * z1 * density[i + 1]);
  }
};

// Built before main (from erfc and exp: no other static is needed).
const NormalTable kNormal;

EdgeShare Terms(double d, double s, const double* offsets, const double* signs, int terms, double scale, int order) {
  EdgeShare e;
  double psi2 = 0, psi = 0, phi_sum = 0, density_sum = 0, z_density = 0;
  for (int k = 0; k < terms; ++k) {
    const double z = (d + offsets[k]) / s;
    if (z <= -kFarZ) continue;
    double cdf = 1.0, density = 0;
    if (z < kFarZ) kNormal.At(z, &cdf, &density);
    psi2 += signs[k] * 0.5 * ((z * z + 1) * cdf + z * density);
    psi += signs[k] * (z * cdf + density);
    phi_sum += signs[k] * cdf;
    density_sum += signs[k] * density;
    z_density += signs[k] * z * density;
  }
  if (order == 2) e.f = s * scale * psi2, e.by_d = scale * psi, e.by_s = scale * phi_sum;
  if (order == 1) e.f = scale * psi, e.by_d = phi_sum * scale / s, e.by_s = scale * density_sum / s;
  if (order == 0) e.f = phi_sum, e.by_d = density_sum / s, e.by_s = -z_density / s;
  return e;
}

EdgeShare ShareBeyond(double d, double s, double a, double b) {
  EdgeShare e;
  if (d <= -0.5 * (a + b) - kFarZ * s) return e;
  if (d >= 0.5 * (a + b) + kFarZ * s) {
    e.f = 1;
    return e;
  }
  // A box under half the Gaussian's spread is, to the fourth order of their
  // ratio, a Gaussian of the box's variance (w^2 / 12): one box or none.
  if (a < b) std::swap(a, b);
  if (b < 0.5 * s) {
    s = std::sqrt(s * s + b * b / 12);
    if (a < 0.5 * s) {
      const double offsets[1] = {0}, signs[1] = {1};
      return Terms(d, std::sqrt(s * s + a * a / 12), offsets, signs, 1, 1.0, 0);
    }
    // F = s / a [Psi((d + a/2) / s) - Psi((d - a/2) / s)].
    const double offsets[2] = {0.5 * a, -0.5 * a}, signs[2] = {1, -1};
    return Terms(d, s, offsets, signs, 2, s / a, 1);
  }
  const double offsets[4] = {0.5 * (a + b), 0.5 * (a - b), 0.5 * (b - a), -0.5 * (a + b)};
  const double signs[4] = {1, -1, -1, 1};
  return Terms(d, s, offsets, signs, 4, s / (a * b), 2);
}

// One axis of the blurred pattern at q (tag units), with Gaussian blur s
// and the pixel's box widths a and b along it: for every cell j, its share
// X_j = F(x_j+1 - q) - F(x_j - q) and that share's derivatives by q and by
// s; [first, last] the cells with any share.
struct Axis {
  double share[kMaxCells], by_q[kMaxCells], by_s[kMaxCells];
  int first = 0, last = -1;
};

void BlurredAxis(double q, double s, double a, double b, double origin, double cell, int cells, Axis* axis) {
  // Only the edges within the blur's reach of q are computed: below them
  // F is 0, above them 1.
  const double reach = 0.5 * (a + b) + kFarZ * s;
  // Held to [-1, cells + 1] as doubles first (a NaN fails both tests and
  // is held to cells + 1): a degenerate view can map a pixel to any q.
  const auto edge_index = [&](double x) { return x < -1.0 ? -1 : x <= cells + 1.0 ? static_cast<int>(x) : cells + 1; };
  const int near_lo = std::max(0, edge_index(std::ceil((q - reach - origin) / cell)));
  const int near_hi = std::min(cells, edge_index(std::floor((q + reach - origin) / cell)));
  const auto edge = [&](int j) {
    if (j < near_lo) return EdgeShare{};
    if (j > near_hi) return EdgeShare{1, 0, 0};
    return ShareBeyond(origin + j * cell - q, s, a, b);
  };
  axis->first = std::max(0, near_lo - 1), axis->last = std::min(cells - 1, near_hi);
  EdgeShare previous = edge(axis->first);
  for (int c = axis->first; c <= axis->last; ++c) {
    const EdgeShare e = edge(c + 1);
    axis->share[c] = e.f - previous.f, axis->by_q[c] = previous.by_d - e.by_d, axis->by_s[c] = e.by_s - previous.by_s;
    previous = e;
  }
}

// H^-1 with each corner coordinate moved by kCornerStep in turn: q's change
// per corner coordinate is the difference of the exact maps.
constexpr double kCornerStep = 1e-4;
using SteppedMaps = std::array<Eigen::Matrix3d, kCorners>;

struct Pattern {
  const TagPattern* tag;
  double cell = 0, origin = 0;
  int cells = 0;
  bool White(int r, int c) const { return tag->cells[static_cast<size_t>(r) * cells + c] >= 128; }
};

// How a pixel sees the tag plane: where it falls, q = H^-1(p), the image
// gradients gx and gy of q's two coordinates, the Gaussian's spread along
// each axis (with a floor: the box alone is a sharp image's) and the
// pixel's box widths along it (at least a thousandth of a pixel, where
// the formula's differences stay exact), tag units.
struct Footprint {
  Eigen::Vector2d q, gx, gy;
  double sx = 0, sy = 0;
  double x_box[2] = {0, 0}, y_box[2] = {0, 0};
};

Footprint FootprintAt(const Geometry& g, double u, double v) {
  Footprint f;
  Eigen::Matrix2d grad;
  f.q = ToTag(g.to_tag, u, v, &grad);
  f.gx = grad.row(0).transpose(), f.gy = grad.row(1).transpose();
  const auto spread = [&](const Eigen::Vector2d& e) {
    return std::sqrt(e.dot(g.blur * e) + kMinBlurPx * kMinBlurPx * e.squaredNorm());
  };
  f.sx = spread(f.gx), f.sy = spread(f.gy);
  const auto box = [](double step, const Eigen::Vector2d& e) { return std::max(std::abs(step), 1e-3 * e.norm()); };
  f.x_box[0] = box(f.gx.x(), f.gx), f.x_box[1] = box(f.gx.y(), f.gx);
  f.y_box[0] = box(f.gy.x(), f.gy), f.y_box[1] = box(f.gy.y(), f.gy);
  return f;
}

// The background's share of a pixel: 1 - X Y, X and Y the whole pattern's
// shares along each axis (from its two outer edges).
double OutsideShare(const Pattern& pattern, const Footprint& f) {
  const double first = pattern.origin, last = pattern.origin + pattern.cells * pattern.cell;
  const auto inside = [&](double q, double s, const double* box) {
    return ShareBeyond(last - q, s, box[0], box[1]).f - ShareBeyond(first - q, s, box[0], box[1]).f;
  };
  return 1.0 - inside(f.q.x(), f.sx, f.x_box) * inside(f.q.y(), f.sy, f.y_box);
}

// The pattern's value w at a pixel and its derivatives by q and by the
// spreads.
struct PatternValue {
  double w = 0, w_qx = 0, w_sx = 0, w_qy = 0, w_sy = 0;
};

PatternValue PatternAt(const Pattern& pattern, const Footprint& f) {
  Axis ax, ay;
  BlurredAxis(f.q.x(), f.sx, f.x_box[0], f.x_box[1], pattern.origin, pattern.cell, pattern.cells, &ax);
  BlurredAxis(f.q.y(), f.sy, f.y_box[0], f.y_box[1], pattern.origin, pattern.cell, pattern.cells, &ay);
  // w = sum_r Y_r P_r, P_r = sum_j W_rj X_j (and P's derivatives by x's q and s).
  PatternValue value;
  for (int r = ay.first; r <= ay.last; ++r) {
    double pr = 0, pr_q = 0, pr_s = 0;
    for (int c = ax.first; c <= ax.last; ++c)
      if (pattern.White(r, c)) pr += ax.share[c], pr_q += ax.by_q[c], pr_s += ax.by_s[c];
    value.w += ay.share[r] * pr, value.w_qx += ay.share[r] * pr_q, value.w_sx += ay.share[r] * pr_s;
    value.w_qy += ay.by_q[r] * pr, value.w_sy += ay.by_s[r] * pr;
  }
  return value;
}

// The grey level's derivatives by the parameters at a pixel seen through
// f, whose pattern value is w, with the planes' values a (white) and b
// (black) there.
Row GradientAt(const Params& p, const Geometry& g, const SteppedMaps& stepped, double u, double v, const Footprint& f,
               const PatternValue& w, double a, double b) {
  const Eigen::Vector3d at(1.0, f.q.x(), f.q.y());
  const Eigen::Vector3d white = p.segment<3>(kWhite), black = p.segment<3>(kBlack);
  Row gradient;
  Eigen::Matrix<double, 2, kCorners> dq_by_corner;
  for (int k = 0; k < kCorners; ++k) dq_by_corner.col(k) = (ToTag(stepped[k], u, v, nullptr) - f.q) / kCornerStep;
  const Eigen::Vector2d by_q((a - b) * w.w_qx + (1 - w.w) * black[1] + w.w * white[1],
                             (a - b) * w.w_qy + (1 - w.w) * black[2] + w.w * white[2]);
  gradient.segment<kCorners>(0) = by_q.transpose() * dq_by_corner;
  // ds/dS = g g^T / 2s.
  const double by_sx = (a - b) * w.w_sx / (2 * f.sx), by_sy = (a - b) * w.w_sy / (2 * f.sy);
  const Eigen::Vector2d &gx = f.gx, &gy = f.gy;
  const double by_suu = by_sx * gx.x() * gx.x() + by_sy * gy.x() * gy.x();
  const double by_suv = 2 * (by_sx * gx.x() * gx.y() + by_sy * gy.x() * gy.y());
  const double by_svv = by_sx * gx.y() * gx.y() + by_sy * gy.y() * gy.y();
  // Through S's entries to tu, tv and r.
  const double rho = g.correlation, suv = g.blur(0, 1);
  gradient[kBlur] = by_suu * 2 * g.blur(0, 0) + by_suv * suv;
  gradient[kBlur + 1] = by_svv * 2 * g.blur(1, 1) + by_suv * suv;
  gradient[kBlur + 2] = by_suv * (1 - rho * rho) * std::sqrt(g.blur(0, 0) * g.blur(1, 1));
  gradient.segment<3>(kWhite) = w.w * at.transpose();
  gradient.segment<3>(kBlack) = (1 - w.w) * at.transpose();
  return gradient;
}

struct Sample {
  int u, v;
  double grey;
};

// The pixels the background reaches by under kOutsideShare at p (all of
// them within the margin's outer square).
bool ChoosePixels(const GrayView& image, const Pattern& pattern, const Params& p, std::vector<Sample>* samples) {
  const Geometry g = GeometryOf(p);
  const Eigen::Matrix3d to_image = TagToImage(g.corners);
  const double reach = -pattern.origin;
  double u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
  for (const auto& [x, y] : {std::pair{-reach, -reach}, {reach, -reach}, {reach, reach}, {-reach, reach}}) {
    const Eigen::Vector2d c = MapPoint(to_image, x, y);
    if (!c.allFinite()) return false;
    u0 = std::min(u0, c.x()), u1 = std::max(u1, c.x()), v0 = std::min(v0, c.y()), v1 = std::max(v1, c.y());
  }
  if (u0 < 0 || v0 < 0 || u1 > image.width - 1 || v1 > image.height - 1) return false;
  for (int v = static_cast<int>(std::ceil(v0)); v <= static_cast<int>(v1); ++v)
    for (int u = static_cast<int>(std::ceil(u0)); u <= static_cast<int>(u1); ++u) {
      // Outside the margin's outer square the background has half or more.
      const Eigen::Vector2d q = ToTag(g.to_tag, u, v, nullptr);
      if (!(std::abs(q.x()) < reach && std::abs(q.y()) < reach)) continue;
      if (OutsideShare(pattern, FootprintAt(g, u, v)) < kOutsideShare) samples->push_back({u, v, 1.0 * image.at(u, v)});
    }
  return true;
}

// The blur's parameters within what S can mean: spreads from e^-6 (S's
// gradient is nil there, and the floor kMinBlurPx takes over) to e^2 px,
// correlation within +-tanh(3).
void HoldBlurInRange(Params* p) {
  for (int k = kBlur; k < kBlur + 2; ++k) (*p)[k] = std::clamp((*p)[k], -6.0, 2.0);
  (*p)[kBlur + 2] = std::clamp((*p)[kBlur + 2], -3.0, 3.0);
}

// p's blur parameters for S (held in range).
void SetBlur(const Eigen::Matrix2d& s, Params* p) {
  const double su = std::sqrt(std::max(s(0, 0), 0.0)), sv = std::sqrt(std::max(s(1, 1), 0.0));
  (*p)[kBlur] = std::log(std::max(su, 1e-9)), (*p)[kBlur + 1] = std::log(std::max(sv, 1e-9));
  (*p)[kBlur + 2] = su > 0 && sv > 0 ? std::atanh(std::clamp(s(0, 1) / (su * sv), -0.995, 0.995)) : 0.0;
  HoldBlurInRange(p);
}

using NormalMatrix = Eigen::Matrix<double, kParams, kParams>;

// One fit's passes over its pixels, with the space they reuse.
class Passes {
 public:
  Passes(const Pattern& pattern, std::vector<Sample> samples)
      : pattern_(pattern),
        samples_(std::move(samples)),
        footprints_(samples_.size()),
        values_(samples_.size()),
        jacobian_(samples_.size(), kParams),
        residuals_(samples_.size()) {}

  // The first pass: p's planes by linear least squares at its geometry and
  // blur, then the sum of squared residuals there with J^T J and J^T r.
  double FirstPass(Params* p, NormalMatrix* normal, Params* rhs) {
    Model(*p);
    Eigen::Matrix<double, 6, 6> levels_normal = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> levels_rhs = Eigen::Matrix<double, 6, 1>::Zero();
    for (size_t i = 0; i < samples_.size(); ++i) {
      const double w = values_[i].w;
      const Eigen::Vector2d& q = footprints_[i].q;
      Eigen::Matrix<double, 6, 1> row;
      row << w, w * q.x(), w * q.y(), 1 - w, (1 - w) * q.x(), (1 - w) * q.y();
      levels_normal += row * row.transpose(), levels_rhs += samples_[i].grey * row;
    }
    p->segment<6>(kWhite) = levels_normal.ldlt().solve(levels_rhs);
    return Assemble(*p, normal, rhs);
  }

  // The sum of squared residuals at p.
  double Residuals(const Params& p) {
    Model(p);
    return Assemble(p, nullptr, nullptr);
  }

  // J^T J and J^T r at p, the point of the last pass: a step is checked by
  // its cost alone, and only one taken needs them.
  void Derivatives(const Params& p, NormalMatrix* normal, Params* rhs) { Assemble(p, normal, rhs); }

  size_t size() const { return samples_.size(); }

 private:
  // The pattern's value at every pixel, at p's geometry and blur.
  void Model(const Params& p) {
    geometry_ = GeometryOf(p);
    for (size_t i = 0; i < samples_.size(); ++i) {
      footprints_[i] = FootprintAt(geometry_, samples_[i].u, samples_[i].v);
      values_[i] = PatternAt(pattern_, footprints_[i]);
    }
  }

  double Assemble(const Params& p, NormalMatrix* normal, Params* rhs) {
    SteppedMaps stepped;
    if (normal)
      for (int k = 0; k < kCorners; ++k) {
        std::array<Eigen::Vector2d, 4> corners = geometry_.corners;
        corners[k / 2][k % 2] += kCornerStep;
        stepped[k] = TagToImage(corners).inverse();
      }
    for (size_t i = 0; i < samples_.size(); ++i) {
      const Footprint& f = footprints_[i];
      const Eigen::Vector3d at(1.0, f.q.x(), f.q.y());
      const double a = p.segment<3>(kWhite).dot(at), b = p.segment<3>(kBlack).dot(at);
      const Eigen::Index row = static_cast<Eigen::Index>(i);
      residuals_[row] = samples_[i].grey - (b + (a - b) * values_[i].w);
      if (normal)
        jacobian_.row(row) = GradientAt(p, geometry_, stepped, samples_[i].u, samples_[i].v, f, values_[i], a, b);
    }
    if (normal) {
      normal->setZero();
      normal->selfadjointView<Eigen::Lower>().rankUpdate(jacobian_.transpose());
      *normal = normal->selfadjointView<Eigen::Lower>();
      *rhs = jacobian_.transpose() * residuals_;
    }
    return residuals_.squaredNorm();
  }

  Pattern pattern_;
  std::vector<Sample> samples_;
  Geometry geometry_;
  std::vector<Footprint> footprints_;
  std::vector<PatternValue> values_;
  Eigen::Matrix<double, Eigen::Dynamic, kParams> jacobian_;
  Eigen::VectorXd residuals_;
};

}  // namespace

bool FitTagModel(const GrayView& image, const std::array<Eigen::Vector2d, 4>& corners, const TagPattern& pattern,
                 const TagModelFitOptions& options, TagModelFit* out) {
  if (image.data == nullptr || !pattern.black_border_outermost || pattern.total_width > kMaxCells) return false;
  Pattern model{&pattern, 2.0 / pattern.width_at_border, 0, pattern.total_width};
  model.origin = -1.0 - model.cell;
  Params p = Params::Zero();
  for (int k = 0; k < 4; ++k) p.segment<2>(2 * k) = corners[k] + options.starting_shift_px[k];
  // The pixels are chosen at the selection blur (or the starting one, if
  // more), the fit starts from the starting blur.
  const double selection_px =
      std::max(options.selection_blur_px, std::sqrt(options.starting_blur_px2.diagonal().maxCoeff()));
  p[kBlur] = p[kBlur + 1] = std::log(selection_px);
  std::vector<Sample> samples;
  if (!ChoosePixels(image, model, p, &samples) || samples.size() < 4 * kParams) return false;
  Passes passes(model, std::move(samples));
  SetBlur(options.starting_blur_px2, &p);
  NormalMatrix normal;
  Params rhs;
  // The damping starts at 1e-2: from 1e-3, 0.86 steps a fit were refused
  // on the gym-like clip, from 1e-2 0.40, at the same centre errors.
  double cost = passes.FirstPass(&p, &normal, &rhs), damping = 1e-2;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    NormalMatrix damped = normal;
    // Marquardt's scaling, with a floor: a sharp image's blur parameters
    // have next to no curvature, and would otherwise take any step.
    damped.diagonal() += damping * normal.diagonal().cwiseMax(1e-6 * normal.diagonal().maxCoeff());
    Params step = damped.ldlt().solve(rhs);
    // The log spreads and the correlation's atanh by at most 1 a step.
    step.segment<3>(kBlur) = step.segment<3>(kBlur).cwiseMax(-1.0).cwiseMin(1.0);
    Params tried = p + step;
    HoldBlurInRange(&tried);
    // A step within the corners' tolerance ends the fit without a pass to
    // check it. It is taken if it leaves the blur all but unmoved (a sharp
    // tag's is held at its range's end): it can change the model little
    // (the residual RMS that may refuse the fit is then the last pass's).
    // If it moves the blur more, it is not taken: checked by a pass, such
    // steps lowered the cost in a third of the cases on the gym-like clip
    // (bench/run_speed.sh; the fit is at its noise floor), and moved no
    // corner by more than the tolerance.
    if (step.head<kCorners>().cwiseAbs().maxCoeff() < options.corner_tolerance_px) {
      if ((tried - p).segment<3>(kBlur).cwiseAbs().maxCoeff() < kBlurTolerance) p = tried;
      break;
    }
    const double tried_cost = passes.Residuals(tried);
    if (!(tried_cost < cost)) {
      damping *= 10;
      if (damping > 1e6) break;
      continue;
    }
    const bool converged = cost - tried_cost < 1e-3 * cost;
    p = tried, cost = tried_cost;
    if (converged) break;
    passes.Derivatives(p, &normal, &rhs);
    damping = std::max(damping / 10, 1e-7);
  }
  const Geometry g = GeometryOf(p);
  const double cell_px = 0.25 * model.cell *
                         ((corners[1] - corners[0]).norm() + (corners[2] - corners[1]).norm() +
                          (corners[3] - corners[2]).norm() + (corners[0] - corners[3]).norm()) /
                         2.0;
  for (int k = 0; k < 4; ++k)
    if (!g.corners[k].allFinite() || (g.corners[k] - corners[k]).norm() > options.max_shift_cells * cell_px)
      return false;
  TagModelFit fit;
  fit.contrast = p[kWhite] - p[kBlack];
  fit.residual_rms = std::sqrt(cost / static_cast<double>(passes.size()));
  if (!(fit.contrast >= options.min_contrast) || !(fit.residual_rms <= options.max_residual_of_contrast * fit.contrast))
    return false;
  // A blur the Gaussian stands for poorly (a long motion blur is a box).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> blur(g.blur);
  if (!(blur.eigenvalues().maxCoeff() <= options.max_blur_px * options.max_blur_px)) return false;
  fit.corners_px = g.corners;
  fit.centre_px = MapPoint(TagToImage(g.corners), 0.0, 0.0);
  fit.blur_px2 = g.blur;
  *out = fit;
  return true;
}

}  // namespace dltsync
