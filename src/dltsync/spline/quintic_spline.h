// Quintic smoothing spline of one coordinate sampled at increasing times.
//
// Minimises  sum_i w_i (y_i - f(t_i))^2 + lambda * h^5 * integral (f'''(t))^2 dt
// over all f with a square-integrable third derivative; the minimiser is the
// natural quintic spline with knots at the t_i (Wood & Jennings 1979; the
// same estimator as Woltring's GCVSPL with m = 3). The weights w_i (1 unless
// given; a sample of weight w has noise variance sigma^2 / w) are scaled to
// mean 1; RSS and the trace below are the weighted ones. h is the mean
// sample spacing, which makes lambda dimensionless (it is the lambda of the
// problem with time measured in samples).
//   lambda > 0: smoothing;  lambda = 0: exact interpolation;
//   by default lambda minimises the generalised cross-validation score
//   GCV(lambda) = n * RSS / (n - trace A(lambda))^2  (Craven & Wahba 1979),
//   with trace A from the band of the inverse (Hutchinson & de Hoog 1985).
// The fit is represented in the B-spline basis (Eigen's Splines module) and
// then converted to per-interval Taylor polynomials for fast evaluation.
// Preconditions: at least kMinSamples samples, times strictly increasing.
// Values exist only on [t_0, t_{n-1}]: no extrapolation.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace dltsync {

struct SplineOptions {
  enum class Mode {
    kGcv,          // lambda by generalised cross-validation (default)
    kFixedLambda,  // the lambda below (0 interpolates exactly)
  };
  Mode mode = Mode::kGcv;
  // Smoothing parameter for kFixedLambda, dimensionless (see above), >= 0.
  double lambda = 0.0;
  // Search range of log10(lambda) for kGcv. The spline acts like a low-pass
  // filter with cut-off near lambda^(-1/6) rad per sample: 1e-4 passes up to
  // Nyquist (interpolation), 1e7 cuts at 0.07 rad/sample (0.5 Hz at 50 fps).
  // Beyond 1e7 the band solve loses more than 1e-6 of the value.
  double gcv_log10_lambda_min = -4.0;
  double gcv_log10_lambda_max = 7.0;

  bool IsValid(std::string* error) const;
};

class QuinticSpline {
 public:
  static constexpr int kDegree = 5;
  static constexpr int kMinSamples = 3;

  // Fits the spline; weights empty (all 1) or one > 0 per sample. Returns
  // nullopt if the samples break the preconditions.
  static std::optional<QuinticSpline> Fit(const std::vector<double>& t, const std::vector<double>& y,
                                          const SplineOptions& options, const std::vector<double>& weights = {});
  // One spline per coordinate sampled at the same times with the same
  // weights (a track's u and v), each with its own lambda, as Fit would give
  // it; what depends on the times alone is computed once, and so is each
  // lambda of the GCV grid's factor and hat-matrix trace. An entry is
  // nullopt where Fit would return nullopt.
  static std::vector<std::optional<QuinticSpline>> FitEach(const std::vector<double>& t,
                                                           const std::vector<const std::vector<double>*>& ys,
                                                           const SplineOptions& options,
                                                           const std::vector<double>& weights = {});

  double t_begin() const { return breaks_.front(); }
  double t_end() const { return breaks_.back(); }
  bool Contains(double t) const { return t >= t_begin() && t <= t_end(); }

  // The value (derivative 0) or a derivative (1..5) at t, in y units per
  // second^order. Precondition: Contains(t).
  double Evaluate(double t, int derivative = 0) const;
  // Value and first derivative at once (the sync hot path).
  void EvaluateWithSlope(double t, double* value, double* slope_per_s) const;

  double lambda() const { return lambda_; }
  // Effective degrees of freedom, trace of the hat matrix (n when interpolating).
  double degrees_of_freedom() const { return degrees_of_freedom_; }
  // Root-mean-square residual of the fit at the samples (weighted), in y units.
  double rms_residual() const { return rms_residual_; }
  int sample_count() const { return static_cast<int>(breaks_.size()); }

 private:
  int Interval(double t) const;

  std::vector<double> breaks_;                 // the sample times, in s
  std::vector<std::array<double, 6>> taylor_;  // per interval, in powers of (t - break)
  double lambda_ = 0.0;
  double degrees_of_freedom_ = 0.0;
  double rms_residual_ = 0.0;
};

}  // namespace dltsync
