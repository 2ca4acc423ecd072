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
  double ld[kBand + 1];  // L(j, k) D(k) for the row j, at [j - k]
  for (int j = 0; j < n; ++j) {
    double d = m->at(j, 0);
    for (int k = std::max(0, j - kBand); k < j; ++k) {
      ld[j - k] = m->at(j, j - k) * m->at(k, 0);
      d -= m->at(j, j - k) * ld[j - k];
    }
    if (!(d > 0.0)) return false;
    m->at(j, 0) = d;
    const double inverse_d = 1.0 / d;
    for (int i = j + 1; i <= std::min(n - 1, j + kBand); ++i) {
      double s = m->at(i, i - j);
      for (int k = std::max(0, i - kBand); k < j; ++k) s -= m->at(i, i - k) * ld[j - k];
      m->at(i, i - j) = s * inverse_d;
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
// recurrences, as used for GCV by Hutchinson & de Hoog 1985), into
// *inverse (of f's size), every entry of whose band is written.
void BandOfInverse(const BandMatrix& f, BandMatrix* inverse) {
  const int n = f.size();
  BandMatrix& s = *inverse;
  for (int i = n - 1; i >= 0; --i) {
    const int last = std::min(n - 1, i + kBand);
    for (int j = last; j > i; --j) {
      double v = 0.0;
      for (int k = i + 1; k < j; ++k) v -= f.at(k, k - i) * s.at(j, j - k);  // S(k, j), k < j
      for (int k = j; k <= last; ++k) v -= f.at(k, k - i) * s.at(k, k - j);
      s.at(j, j - i) = v;
    }
    double v = 1.0 / f.at(i, 0);
    for (int k = i + 1; k <= last; ++k) v -= f.at(k, k - i) * s.at(k, k - i);
    s.at(i, 0) = v;
  }
}

// Everything about the fit that depends on the sample times and weights
// alone, in scaled time: shared by every coordinate sampled at those times.
struct Basis {
  int n = 0;  // samples
  int m = 0;  // basis functions, n + 4
  EigenSpline::KnotVectorType knots;
  std::vector<int> first_basis;               // per sample: index of its first nonzero basis function
  std::vector<std::array<double, kOrder>> b;  // per sample: the nonzero basis values
  // Per interval j (basis functions j..j+5 are nonzero on it): their
  // derivatives 0..5 at its left end, from the right, der[j][k * kOrder + a].
  std::vector<std::array<double, kOrder * kOrder>> der;
  BandMatrix gram{0};     // B'WB
  BandMatrix penalty{0};  // Omega, the integrals of B_i''' B_j'''
  std::vector<double> w;  // per sample, mean 1
};

// The integrals of x^0, x^2 and x^4 over [-L/2, L/2].
struct EvenMoments {
  explicit EvenMoments(double half_length)
      : x0(2.0 * half_length),
        x2(2.0 * half_length * half_length * half_length / 3.0),
        x4(2.0 * std::pow(half_length, 5) / 5.0) {}
  double x0, x2, x4;
};

// The integral over [-L/2, L/2] of (a0 + a1 x + a2 x^2)(c0 + c1 x + c2 x^2):
// the odd powers integrate to 0.
double QuadraticProductIntegral(const double a[3], const double c[3], const EvenMoments& m) {
  return a[0] * c[0] * m.x0 + (a[0] * c[2] + a[1] * c[1] + a[2] * c[0]) * m.x2 + a[2] * c[2] * m.x4;
}

Basis SetupBasis(const std::vector<double>& s, const std::vector<double>& w) {
  Basis p;
  p.n = static_cast<int>(s.size());
  p.m = p.n + 4;
  p.w = w;
  p.knots.resize(p.m + kOrder);
  for (int i = 0; i < kOrder; ++i) {
    p.knots(i) = s.front();
    p.knots(p.m + i) = s.back();
  }
  for (int i = 1; i + 1 < p.n; ++i) p.knots(kBand + i) = s[i];

  p.gram = BandMatrix(p.m);
  p.penalty = BandMatrix(p.m);
  p.first_basis.resize(p.n);
  p.b.resize(p.n);
  // Per interval j, the derivatives 0..5 of basis functions j..j+5 at its
  // left end, s_j, from the right: the Taylor coefficients of the fit, the
  // basis values at the sample s_j, and the penalty below.
  p.der.resize(p.n - 1);
  for (int j = 0; j + 1 < p.n; ++j) {
    const auto left =
        EigenSpline::BasisFunctionDerivatives(s[j], QuinticSpline::kDegree, QuinticSpline::kDegree, p.knots);
    for (int a = 0; a < kOrder; ++a)
      for (int k = 0; k < kOrder; ++k) p.der[j][k * kOrder + a] = left(k, a);
  }
  // Sample i < n - 1 is the left end of interval i (knot kBand + i); the
  // last sample is the right end of the last interval.
  for (int i = 0; i < p.n; ++i) {
    const bool last = i + 1 == p.n;
    p.first_basis[i] = last ? p.n - 2 : i;
    if (last) {
      const auto basis = EigenSpline::BasisFunctions(s[i], QuinticSpline::kDegree, p.knots);
      for (int a = 0; a < kOrder; ++a) p.b[i][a] = basis(a);
    } else {
      for (int a = 0; a < kOrder; ++a) p.b[i][a] = p.der[i][a];
    }
    const auto& basis = p.b[i];
    const int f = p.first_basis[i];
    for (int a = 0; a < kOrder; ++a)
      for (int c = 0; c <= a; ++c) p.gram.sym(f + a, f + c) += w[i] * basis[a] * basis[c];
  }
  // On interval j a quintic B-spline's third derivative is d3 + d4 x +
  // d5 x^2 / 2, the d_k at the interval's middle and x from there, and the
  // penalty's products integrate exactly in closed form. (Expanded about the
  // middle, not the left end, the null space of quadratics is kept to
  // rounding at the largest lambda.) The middle's d_k come from the left
  // end's by the same Taylor series, d5 being constant on the interval.
  for (int j = 0; j + 1 < p.n; ++j) {
    const double length = s[j + 1] - s[j], half = 0.5 * length;
    const EvenMoments moments(half);
    double third[kOrder][3];
    for (int a = 0; a < kOrder; ++a) {
      const double d3 = p.der[j][3 * kOrder + a], d4 = p.der[j][4 * kOrder + a], d5 = p.der[j][5 * kOrder + a];
      third[a][0] = d3 + half * (d4 + 0.5 * half * d5);
      third[a][1] = d4 + half * d5;
      third[a][2] = 0.5 * d5;
    }
    for (int a = 0; a < kOrder; ++a)
      for (int c = 0; c <= a; ++c) p.penalty.sym(j + a, j + c) += QuadraticProductIntegral(third[a], third[c], moments);
  }
  return p;
}

// One coordinate's samples on a basis.
struct Problem {
  const Basis& basis;
  const std::vector<double>& y;
  std::vector<double> bty;  // B'Wy
};

Problem SetupProblem(const Basis& basis, const std::vector<double>& y) {
  Problem p{basis, y, std::vector<double>(basis.m, 0.0)};
  for (int i = 0; i < basis.n; ++i)
    for (int a = 0; a < kOrder; ++a) p.bty[basis.first_basis[i] + a] += basis.w[i] * basis.b[i][a] * y[i];
  return p;
}

struct Solution {
  std::vector<double> coefficients;
  double rss = 0.0;
  double trace = 0.0;
  bool ok = false;
};

double Rss(const Problem& p, const std::vector<double>& c) {
  const Basis& basis = p.basis;
  double rss = 0.0;
  for (int i = 0; i < basis.n; ++i) {
    double f = 0.0;
    for (int a = 0; a < kOrder; ++a) f += basis.b[i][a] * c[basis.first_basis[i] + a];
    rss += basis.w[i] * (p.y[i] - f) * (p.y[i] - f);
  }
  return rss;
}

// trace A = sum_i w_i b_i' M^-1 b_i over each sample's nonzero basis
// values, from the band of the inverse.
double HatTrace(const Basis& basis, const BandMatrix& inverse) {
  double trace = 0.0;
  for (int i = 0; i < basis.n; ++i) {
    const int f = basis.first_basis[i];
    const auto& b = basis.b[i];
    double diagonal = 0.0, off_diagonal = 0.0;
    for (int a = 0; a < kOrder; ++a) {
      diagonal += b[a] * b[a] * inverse.at(f + a, 0);
      for (int c = 0; c < a; ++c) off_diagonal += b[a] * b[c] * inverse.at(f + a, a - c);
    }
    trace += basis.w[i] * (diagonal + 2.0 * off_diagonal);
  }
  return trace;
}

// What one lambda costs whatever the coordinate, so shared by every
// coordinate sampled at the basis' times: M = B'WB + lambda Omega, its
// factor, and trace A(lambda). The matrices are work space of the basis'
// size, reused from one lambda to the next.
struct Smoother {
  explicit Smoother(const Basis& b) : basis(b), factor(b.m), inverse(b.m) {}
  const Basis& basis;
  BandMatrix factor;       // M, then its LDL' factor
  BandMatrix inverse;      // the band of M^-1
  BandMatrix original{0};  // M itself where the solves refine (empty otherwise)
  double trace = 0.0;      // trace A
  bool ok = false;         // M was positive definite
  bool refine() const { return original.size() > 0; }
};

// Sets *s to lambda: M's factor and trace A; with refine, M kept for the
// solves' iterative refinement.
void FactorSmoothing(double lambda, bool refine, Smoother* s) {
  const Basis& basis = s->basis;
  BandMatrix& m = s->factor;
  for (int i = 0; i < basis.m; ++i)
    for (int d = 0; d <= kBand && d <= i; ++d) m.at(i, d) = basis.gram.at(i, d) + lambda * basis.penalty.at(i, d);
  s->original = refine ? m : BandMatrix(0);
  s->trace = 0.0;
  s->ok = FactorLdl(&m);
  if (s->ok) {
    BandOfInverse(m, &s->inverse);
    s->trace = HatTrace(basis, s->inverse);
  }
}

// One coordinate's smoothing spline at the smoother's lambda.
Solution SolveSmoothing(const Smoother& s, const Problem& p) {
  const Basis& basis = p.basis;
  Solution sol;
  if (!s.ok) return sol;
  sol.coefficients = p.bty;
  SolveLdl(s.factor, &sol.coefficients);
  // Large lambda makes M ill-conditioned (its condition grows like lambda);
  // iterative refinement recovers the digits that the factorisation lost.
  for (int pass = 0; s.refine() && pass < 2; ++pass) {
    std::vector<double> residual = p.bty;
    for (int i = 0; i < basis.m; ++i)
      for (int j = std::max(0, i - kBand); j <= std::min(basis.m - 1, i + kBand); ++j)
        residual[i] -= s.original.sym(i, j) * sol.coefficients[j];
    SolveLdl(s.factor, &residual);
    for (int i = 0; i < basis.m; ++i) sol.coefficients[i] += residual[i];
  }
  sol.rss = Rss(p, sol.coefficients);
  sol.trace = s.trace;
  sol.ok = true;
  return sol;
}

// lambda = 0: minimise c' Omega c subject to B c = y (the natural interpolant),
// through the KKT system, which is sparse, symmetric and indefinite.
Solution SolveInterpolation(const Problem& p) {
  const Basis& basis = p.basis;
  Solution sol;
  std::vector<Eigen::Triplet<double>> triplets;
  for (int i = 0; i < basis.m; ++i)
    for (int j = std::max(0, i - kBand); j <= std::min(basis.m - 1, i + kBand); ++j)
      if (basis.penalty.sym(i, j) != 0.0) triplets.emplace_back(i, j, basis.penalty.sym(i, j));
  for (int i = 0; i < basis.n; ++i)
    for (int a = 0; a < kOrder; ++a) {
      triplets.emplace_back(basis.m + i, basis.first_basis[i] + a, basis.b[i][a]);
      triplets.emplace_back(basis.first_basis[i] + a, basis.m + i, basis.b[i][a]);
    }
  Eigen::SparseMatrix<double> kkt(basis.m + basis.n, basis.m + basis.n);
  kkt.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(kkt);
  if (lu.info() != Eigen::Success) return sol;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(basis.m + basis.n);
  for (int i = 0; i < basis.n; ++i) rhs(basis.m + i) = p.y[i];
  const Eigen::VectorXd x = lu.solve(rhs);
  if (lu.info() != Eigen::Success) return sol;
  sol.coefficients.assign(x.data(), x.data() + basis.m);
  sol.rss = Rss(p, sol.coefficients);
  sol.trace = basis.n;
  sol.ok = true;
  return sol;
}

double Gcv(const Problem& p, const Solution& s) {
  const int n = p.basis.n;
  const double dof_left = n - s.trace;
  if (!s.ok || dof_left <= 1e-9) return std::numeric_limits<double>::infinity();
  return n * s.rss / (dof_left * dof_left);
}

// Brent's minimisation of f on [lo, hi] from an interior point x with
// value fx below f at both ends (a bracket): parabolic steps through the
// three best points, golden-section steps where a parabola would not
// shrink the bracket fast enough, until x is within tol of the minimum.
// Returns the best point; *best: f there.
template <typename F>
double BrentMinimum(const F& f, double lo, double hi, double x, double fx, double tol, int max_steps, double* best) {
  const double golden = 0.5 * (3.0 - std::sqrt(5.0));  // the smaller golden part
  double w = x, v = x, fw = fx, fv = fx;
  double step = 0.0, previous_step = 0.0;
  for (int it = 0; it < max_steps; ++it) {
    const double middle = 0.5 * (lo + hi);
    if (std::abs(x - middle) <= 2.0 * tol - 0.5 * (hi - lo)) break;
    bool parabolic = false;
    if (std::abs(previous_step) > tol) {
      // The parabola through (x, fx), (w, fw), (v, fv): its vertex x + p / q.
      double r = (x - w) * (fx - fv), q = (x - v) * (fx - fw), p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = std::abs(q);
      if (std::abs(p) < std::abs(0.5 * q * previous_step) && p > q * (lo - x) && p < q * (hi - x)) {
        previous_step = step;
        step = p / q;
        parabolic = true;
        if ((x + step) - lo < 2.0 * tol || hi - (x + step) < 2.0 * tol) step = middle > x ? tol : -tol;
      }
    }
    if (!parabolic) {
      previous_step = x >= middle ? lo - x : hi - x;
      step = golden * previous_step;
    }
    const double u = std::abs(step) >= tol ? x + step : x + (step > 0 ? tol : -tol);
    const double fu = f(u);
    if (fu <= fx) {
      (u >= x ? lo : hi) = x;
      v = w, fv = fw, w = x, fw = fx, x = u, fx = fu;
    } else {
      (u < x ? lo : hi) = u;
      if (fu <= fw || w == x) {
        v = w, fv = fw, w = u, fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u, fv = fu;
      }
    }
  }
  *best = fx;
  return x;
}

// Each coordinate's smoothing parameter and solution: the given lambda, or
// GCV's. GCV is not always unimodal in lambda: a coarse grid first, each
// grid lambda factored once for every coordinate, then per coordinate
// Brent's search in the bracket of its best grid point, to 0.002 in
// log10(lambda) (the offsets move by about 1e-3 us per 0.001: sync_speed.md).
std::vector<Solution> SolveForLambdas(const Basis& basis, const std::vector<Problem>& problems,
                                      const SplineOptions& options, std::vector<double>* lambdas) {
  const size_t count = problems.size();
  std::vector<Solution> solutions(count);
  lambdas->assign(count, options.lambda);
  Smoother smoother(basis);
  if (options.mode == SplineOptions::Mode::kFixedLambda) {
    if (options.lambda > 0.0) FactorSmoothing(options.lambda, true, &smoother);
    for (size_t k = 0; k < count; ++k)
      solutions[k] = options.lambda == 0.0 ? SolveInterpolation(problems[k]) : SolveSmoothing(smoother, problems[k]);
    return solutions;
  }
  const double step = 1.0;
  std::vector<double> best_x(count, options.gcv_log10_lambda_min);
  std::vector<double> best_v(count, std::numeric_limits<double>::infinity());
  for (double x = options.gcv_log10_lambda_min; x <= options.gcv_log10_lambda_max + 1e-9; x += step) {
    FactorSmoothing(std::pow(10.0, x), false, &smoother);
    for (size_t k = 0; k < count; ++k) {
      const double v = Gcv(problems[k], SolveSmoothing(smoother, problems[k]));
      if (v < best_v[k]) best_v[k] = v, best_x[k] = x;
    }
  }
  for (size_t k = 0; k < count; ++k) {
    const auto gcv = [&](double x) {
      FactorSmoothing(std::pow(10.0, x), false, &smoother);
      return Gcv(problems[k], SolveSmoothing(smoother, problems[k]));
    };
    const double lo = std::max(options.gcv_log10_lambda_min, best_x[k] - step);
    const double hi = std::min(options.gcv_log10_lambda_max, best_x[k] + step);
    // Brent returns its best point, which is never worse than the grid's.
    double at_best = best_v[k];
    const double x =
        std::isfinite(best_v[k]) ? BrentMinimum(gcv, lo, hi, best_x[k], best_v[k], 1e-3, 20, &at_best) : best_x[k];
    (*lambdas)[k] = std::pow(10.0, x);
    FactorSmoothing((*lambdas)[k], true, &smoother);
    solutions[k] = SolveSmoothing(smoother, problems[k]);
  }
  return solutions;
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
  return std::move(FitEach(t, {&y}, options, weights).front());
}

std::vector<std::optional<QuinticSpline>> QuinticSpline::FitEach(const std::vector<double>& t,
                                                                 const std::vector<const std::vector<double>*>& ys,
                                                                 const SplineOptions& options,
                                                                 const std::vector<double>& weights) {
  std::vector<std::optional<QuinticSpline>> fits(ys.size());
  const int n = static_cast<int>(t.size());
  std::string error;
  if (n < kMinSamples || (!weights.empty() && weights.size() != t.size()) || !options.IsValid(&error)) return fits;
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(t[i])) return fits;
    if (i > 0 && !(t[i] > t[i - 1])) return fits;
    if (!weights.empty() && !(weights[i] > 0.0 && std::isfinite(weights[i]))) return fits;
  }
  // Weights scaled to mean 1, so that lambda means what it means unweighted.
  std::vector<double> w(n, 1.0);
  if (!weights.empty()) {
    const double mean = std::accumulate(weights.begin(), weights.end(), 0.0) / n;
    for (int i = 0; i < n; ++i) w[i] = weights[i] / mean;
  }
  // Time in units of the mean sample spacing keeps the system well scaled.
  const double h = (t.back() - t.front()) / (n - 1);
  std::vector<double> s(n);
  for (int i = 0; i < n; ++i) s[i] = (t[i] - t.front()) / h;
  s.back() = n - 1.0;
  const Basis basis = SetupBasis(s, w);
  std::vector<size_t> fitted;  // the coordinates with a value at every sample
  std::vector<Problem> problems;
  for (size_t coordinate = 0; coordinate < ys.size(); ++coordinate) {
    const std::vector<double>& y = *ys[coordinate];
    if (y.size() != t.size() || !std::all_of(y.begin(), y.end(), [](double v) { return std::isfinite(v); })) continue;
    fitted.push_back(coordinate);
    problems.push_back(SetupProblem(basis, y));
  }
  std::vector<double> lambdas;
  const std::vector<Solution> solutions = SolveForLambdas(basis, problems, options, &lambdas);
  for (size_t k = 0; k < fitted.size(); ++k) {
    const Solution& best = solutions[k];
    if (!best.ok) continue;
    QuinticSpline spline;
    spline.breaks_ = t;
    spline.lambda_ = lambdas[k];
    spline.degrees_of_freedom_ = best.trace;
    spline.rms_residual_ = std::sqrt(best.rss / n);
    spline.taylor_.resize(n - 1);
    for (int j = 0; j + 1 < n; ++j) {  // basis functions j..j+5 are nonzero on interval j
      double factorial = 1.0, h_power = 1.0;
      for (int k = 0; k <= kDegree; ++k) {
        if (k > 0) factorial *= k, h_power *= h;
        double d = 0.0;
        for (int a = 0; a < kOrder; ++a) d += best.coefficients[j + a] * basis.der[j][k * kOrder + a];
        spline.taylor_[j][k] = d / (h_power * factorial);
      }
    }
    fits[fitted[k]] = std::move(spline);
  }
  return fits;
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
