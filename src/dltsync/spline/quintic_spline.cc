#include "dltsync/spline/quintic_spline.h"

#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <unsupported/Eigen/Splines>

namespace dltsync {
namespace {

constexpr int kOrder = QuinticSpline::kDegree + 1;  // 6 basis functions per interval
constexpr int kBand = QuinticSpline::kDegree;       // half bandwidth of B'B and Omega
using EigenSpline = Eigen::Spline<double, 1, QuinticSpline::kDegree>;

// A symmetric positive definite band matrix of half bandwidth kBand, lower
// half stored: at(i, d) = M(i, i - d).
class BandMatrix {
 public:
  explicit BandMatrix(int size) : size_(size), data_(static_cast<size_t>(size) * (kBand + 1), 0.0) {}
  int size() const { return size_; }
  double& at(int i, int d) { return data_[static_cast<size_t>(i) * (kBand + 1) + d]; }
  double at(int i, int d) const { return data_[static_cast<size_t>(i) * (kBand + 1) + d]; }
  // M(i, j) for |i - j| <= kBand.
  double& sym(int i, int j) { return i >= j ? at(i, i - j) : at(j, j - i); }
  double sym(int i, int j) const { return i >= j ? at(i, i - j) : at(j, j - i); }

 private:
  int size_;
  std::vector<double> data_;
};

// M = L D L' with L unit lower triangular of the same band; stored in place
// (at(i, 0) holds D_i). Returns false if M is not numerically positive definite.
bool FactorLdl(BandMatrix* m) {
  const int n = m->size();
  for (int j = 0; j < n; ++j) {
    double d = m->at(j, 0);
    for (int k = std::max(0, j - kBand); k < j; ++k) d -= m->at(j, j - k) * m->at(j, j - k) * m->at(k, 0);
    if (!(d > 0.0)) return false;
    m->at(j, 0) = d;
    for (int i = j + 1; i <= std::min(n - 1, j + kBand); ++i) {
      double s = m->at(i, i - j);
      for (int k = std::max(0, i - kBand); k < j; ++k) s -= m->at(i, i - k) * m->at(j, j - k) * m->at(k, 0);
      m->at(i, i - j) = s / d;
    }
  }
  return true;
}

void SolveLdl(const BandMatrix& f, std::vector<double>* x) {
  const int n = f.size();
  std::vector<double>& b = *x;
  for (int i = 0; i < n; ++i)
    for (int k = std::max(0, i - kBand); k < i; ++k) b[i] -= f.at(i, i - k) * b[k];
  for (int i = 0; i < n; ++i) b[i] /= f.at(i, 0);
  for (int i = n - 1; i >= 0; --i)
    for (int k = i + 1; k <= std::min(n - 1, i + kBand); ++k) b[i] -= f.at(k, k - i) * b[k];
}

// The entries of M^-1 inside the band, from the LDL' factor (Takahashi's
// recurrences, as used for GCV by Hutchinson & de Hoog 1985).
BandMatrix BandOfInverse(const BandMatrix& f) {
  const int n = f.size();
  BandMatrix s(n);
  for (int i = n - 1; i >= 0; --i) {
    const int last = std::min(n - 1, i + kBand);
    for (int j = last; j > i; --j) {
      double v = 0.0;
      for (int k = i + 1; k <= last; ++k) v -= f.at(k, k - i) * s.sym(k, j);
      s.at(j, j - i) = v;
    }
    double v = 1.0 / f.at(i, 0);
    for (int k = i + 1; k <= last; ++k) v -= f.at(k, k - i) * s.at(k, k - i);
    s.at(i, 0) = v;
  }
  return s;
}

// Everything about the problem that does not depend on lambda, in scaled time.
struct Problem {
  int n = 0;  // samples
  int m = 0;  // basis functions, n + 4
  EigenSpline::KnotVectorType knots;
  std::vector<int> first_basis;               // per sample: index of its first nonzero basis function
  std::vector<std::array<double, kOrder>> b;  // per sample: the nonzero basis values
  BandMatrix gram{0};                         // B'B
  BandMatrix penalty{0};                      // Omega, integral of B_i''' B_j'''
  std::vector<double> bty;                    // B'Wy
  std::vector<double> y;
  std::vector<double> w;  // per sample, mean 1
};

Problem Setup(const std::vector<double>& s, const std::vector<double>& y, const std::vector<double>& w) {
  Problem p;
  p.n = static_cast<int>(s.size());
  p.m = p.n + 4;
  p.y = y;
  p.w = w;
  p.knots.resize(p.m + kOrder);
  for (int i = 0; i < kOrder; ++i) {
    p.knots(i) = s.front();
    p.knots(p.m + i) = s.back();
  }
  for (int i = 1; i + 1 < p.n; ++i) p.knots(kBand + i) = s[i];

  p.gram = BandMatrix(p.m);
  p.penalty = BandMatrix(p.m);
  p.bty.assign(p.m, 0.0);
  p.first_basis.resize(p.n);
  p.b.resize(p.n);
  for (int i = 0; i < p.n; ++i) {
    const int span = static_cast<int>(EigenSpline::Span(s[i], QuinticSpline::kDegree, p.knots));
    const auto basis = EigenSpline::BasisFunctions(s[i], QuinticSpline::kDegree, p.knots);
    p.first_basis[i] = span - kBand;
    for (int a = 0; a < kOrder; ++a) p.b[i][a] = basis(a);
    for (int a = 0; a < kOrder; ++a) {
      p.bty[span - kBand + a] += w[i] * basis(a) * y[i];
      for (int c = 0; c <= a; ++c) p.gram.sym(span - kBand + a, span - kBand + c) += w[i] * basis(a) * basis(c);
    }
  }
  // Third derivatives of quintic B-splines are quadratic on each interval, so
  // 3-point Gauss-Legendre integrates their products exactly.
  const double gauss_x[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
  const double gauss_w[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  for (int j = 0; j + 1 < p.n; ++j) {
    const double half = 0.5 * (s[j + 1] - s[j]);
    const double mid = 0.5 * (s[j + 1] + s[j]);
    const int span = j + kBand;
    for (int g = 0; g < 3; ++g) {
      const auto der =
          EigenSpline::BasisFunctionDerivatives(mid + half * gauss_x[g], 3, QuinticSpline::kDegree, p.knots);
      for (int a = 0; a < kOrder; ++a)
        for (int c = 0; c <= a; ++c)
          p.penalty.sym(span - kBand + a, span - kBand + c) += gauss_w[g] * half * der(3, a) * der(3, c);
    }
  }
  return p;
}

struct Solution {
  std::vector<double> coefficients;
  double rss = 0.0;
  double trace = 0.0;
  bool ok = false;
};

double Rss(const Problem& p, const std::vector<double>& c) {
  double rss = 0.0;
  for (int i = 0; i < p.n; ++i) {
    double f = 0.0;
    for (int a = 0; a < kOrder; ++a) f += p.b[i][a] * c[p.first_basis[i] + a];
    rss += p.w[i] * (p.y[i] - f) * (p.y[i] - f);
  }
  return rss;
}

Solution SolveSmoothing(const Problem& p, double lambda, bool want_trace, bool refine = false) {
  Solution sol;
  BandMatrix m(p.m);
  for (int i = 0; i < p.m; ++i)
    for (int d = 0; d <= kBand && d <= i; ++d) m.at(i, d) = p.gram.at(i, d) + lambda * p.penalty.at(i, d);
  const BandMatrix original = m;
  if (!FactorLdl(&m)) return sol;
  sol.coefficients = p.bty;
  SolveLdl(m, &sol.coefficients);
  // Large lambda makes M ill-conditioned (its condition grows like lambda);
  // iterative refinement recovers the digits that the factorisation lost.
  for (int pass = 0; refine && pass < 2; ++pass) {
    std::vector<double> residual = p.bty;
    for (int i = 0; i < p.m; ++i)
      for (int j = std::max(0, i - kBand); j <= std::min(p.m - 1, i + kBand); ++j)
        residual[i] -= original.sym(i, j) * sol.coefficients[j];
    SolveLdl(m, &residual);
    for (int i = 0; i < p.m; ++i) sol.coefficients[i] += residual[i];
  }
  sol.rss = Rss(p, sol.coefficients);
  if (want_trace) {
    const BandMatrix inv = BandOfInverse(m);
    for (int i = 0; i < p.n; ++i)
      for (int a = 0; a < kOrder; ++a)
        for (int c = 0; c < kOrder; ++c)
          sol.trace += p.w[i] * p.b[i][a] * p.b[i][c] * inv.sym(p.first_basis[i] + a, p.first_basis[i] + c);
  }
  sol.ok = true;
  return sol;
}

// lambda = 0: minimise c' Omega c subject to B c = y (the natural interpolant),
// through the KKT system, which is sparse, symmetric and indefinite.
Solution SolveInterpolation(const Problem& p) {
  Solution sol;
  std::vector<Eigen::Triplet<double>> triplets;
  for (int i = 0; i < p.m; ++i)
    for (int j = std::max(0, i - kBand); j <= std::min(p.m - 1, i + kBand); ++j)
      if (p.penalty.sym(i, j) != 0.0) triplets.emplace_back(i, j, p.penalty.sym(i, j));
  for (int i = 0; i < p.n; ++i)
    for (int a = 0; a < kOrder; ++a) {
      triplets.emplace_back(p.m + i, p.first_basis[i] + a, p.b[i][a]);
      triplets.emplace_back(p.first_basis[i] + a, p.m + i, p.b[i][a]);
    }
  Eigen::SparseMatrix<double> kkt(p.m + p.n, p.m + p.n);
  kkt.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(kkt);
  if (lu.info() != Eigen::Success) return sol;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(p.m + p.n);
  for (int i = 0; i < p.n; ++i) rhs(p.m + i) = p.y[i];
  const Eigen::VectorXd x = lu.solve(rhs);
  if (lu.info() != Eigen::Success) return sol;
  sol.coefficients.assign(x.data(), x.data() + p.m);
  sol.rss = Rss(p, sol.coefficients);
  sol.trace = p.n;
  sol.ok = true;
  return sol;
}

double Gcv(const Problem& p, const Solution& s) {
  const double dof_left = p.n - s.trace;
  if (!s.ok || dof_left <= 1e-9) return std::numeric_limits<double>::infinity();
  return p.n * s.rss / (dof_left * dof_left);
}

}  // namespace

bool SplineOptions::IsValid(std::string* error) const {
  if (mode == Mode::kFixedLambda && !(lambda >= 0.0 && std::isfinite(lambda))) {
    *error = "spline lambda must be a finite number >= 0";
    return false;
  }
  if (!(gcv_log10_lambda_min < gcv_log10_lambda_max)) {
    *error = "spline GCV search range is empty";
    return false;
  }
  return true;
}

std::optional<QuinticSpline> QuinticSpline::Fit(const std::vector<double>& t, const std::vector<double>& y,
                                                const SplineOptions& options, const std::vector<double>& weights) {
  const int n = static_cast<int>(t.size());
  if (n < kMinSamples || y.size() != t.size() || (!weights.empty() && weights.size() != t.size())) return std::nullopt;
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(t[i]) || !std::isfinite(y[i])) return std::nullopt;
    if (i > 0 && !(t[i] > t[i - 1])) return std::nullopt;
    if (!weights.empty() && !(weights[i] > 0.0 && std::isfinite(weights[i]))) return std::nullopt;
  }
  // Weights scaled to mean 1, so that lambda means what it means unweighted.
  std::vector<double> w(n, 1.0);
  if (!weights.empty()) {
    const double mean = std::accumulate(weights.begin(), weights.end(), 0.0) / n;
    for (int i = 0; i < n; ++i) w[i] = weights[i] / mean;
  }
  std::string error;
  if (!options.IsValid(&error)) return std::nullopt;

  // Time in units of the mean sample spacing keeps the system well scaled.
  const double h = (t.back() - t.front()) / (n - 1);
  std::vector<double> s(n);
  for (int i = 0; i < n; ++i) s[i] = (t[i] - t.front()) / h;
  s.back() = n - 1.0;
  const Problem p = Setup(s, y, w);

  Solution best;
  double lambda = options.lambda;
  if (options.mode == SplineOptions::Mode::kFixedLambda) {
    best = lambda == 0.0 ? SolveInterpolation(p) : SolveSmoothing(p, lambda, true, true);
  } else {
    // GCV is not always unimodal in lambda: a coarse grid first, then a
    // golden-section search in the bracket of the best grid point.
    const double step = 1.0;
    double best_x = options.gcv_log10_lambda_min, best_v = std::numeric_limits<double>::infinity();
    for (double x = options.gcv_log10_lambda_min; x <= options.gcv_log10_lambda_max + 1e-9; x += step) {
      const double v = Gcv(p, SolveSmoothing(p, std::pow(10.0, x), true));
      if (v < best_v) best_v = v, best_x = x;
    }
    double lo = std::max(options.gcv_log10_lambda_min, best_x - step);
    double hi = std::min(options.gcv_log10_lambda_max, best_x + step);
    const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = hi - golden * (hi - lo), x2 = lo + golden * (hi - lo);
    double v1 = Gcv(p, SolveSmoothing(p, std::pow(10.0, x1), true));
    double v2 = Gcv(p, SolveSmoothing(p, std::pow(10.0, x2), true));
    for (int it = 0; it < 12; ++it) {  // bracket 2 -> 0.006 in log10(lambda)
      if (v1 < v2) {
        hi = x2, x2 = x1, v2 = v1;
        x1 = hi - golden * (hi - lo);
        v1 = Gcv(p, SolveSmoothing(p, std::pow(10.0, x1), true));
      } else {
        lo = x1, x1 = x2, v1 = v2;
        x2 = lo + golden * (hi - lo);
        v2 = Gcv(p, SolveSmoothing(p, std::pow(10.0, x2), true));
      }
    }
    const double x = std::min(v1, v2) <= best_v ? (v1 < v2 ? x1 : x2) : best_x;
    lambda = std::pow(10.0, x);
    best = SolveSmoothing(p, lambda, true, true);
  }
  if (!best.ok) return std::nullopt;

  QuinticSpline spline;
  spline.breaks_ = t;
  spline.lambda_ = lambda;
  spline.degrees_of_freedom_ = best.trace;
  spline.rms_residual_ = std::sqrt(best.rss / n);
  spline.taylor_.resize(n - 1);
  for (int j = 0; j + 1 < n; ++j) {
    const auto der = EigenSpline::BasisFunctionDerivatives(s[j], kDegree, kDegree, p.knots);
    const int first = static_cast<int>(EigenSpline::Span(s[j], kDegree, p.knots)) - kBand;
    double factorial = 1.0, h_power = 1.0;
    for (int k = 0; k <= kDegree; ++k) {
      if (k > 0) factorial *= k, h_power *= h;
      double d = 0.0;
      for (int a = 0; a < kOrder; ++a) d += best.coefficients[first + a] * der(k, a);
      spline.taylor_[j][k] = d / (h_power * factorial);
    }
  }
  return spline;
}

int QuinticSpline::Interval(double t) const {
  const auto it = std::upper_bound(breaks_.begin(), breaks_.end(), t);
  const int j = static_cast<int>(it - breaks_.begin()) - 1;
  return std::clamp(j, 0, static_cast<int>(taylor_.size()) - 1);
}

double QuinticSpline::Evaluate(double t, int derivative) const {
  if (derivative < 0 || derivative > kDegree) return 0.0;
  const int j = Interval(t);
  const double dt = t - breaks_[j];
  const auto& c = taylor_[j];
  double value = 0.0;
  for (int k = kDegree; k >= derivative; --k) {
    double falling = 1.0;  // k! / (k - derivative)!
    for (int q = 0; q < derivative; ++q) falling *= (k - q);
    value = value * dt + c[k] * falling;
  }
  return value;
}

void QuinticSpline::EvaluateWithSlope(double t, double* value, double* slope_per_s) const {
  const int j = Interval(t);
  const double dt = t - breaks_[j];
  const auto& c = taylor_[j];
  *value = c[0] + dt * (c[1] + dt * (c[2] + dt * (c[3] + dt * (c[4] + dt * c[5]))));
  *slope_per_s = c[1] + dt * (2 * c[2] + dt * (3 * c[3] + dt * (4 * c[4] + dt * 5 * c[5])));
}

}  // namespace dltsync
