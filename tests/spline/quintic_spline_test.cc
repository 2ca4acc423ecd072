#include "dltsync/spline/quintic_spline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace dltsync {
namespace {

std::vector<double> Times(int n, double dt, double t0 = 0.0) {
  std::vector<double> t(n);
  for (int i = 0; i < n; ++i) t[i] = t0 + i * dt;
  return t;
}

SplineOptions Fixed(double lambda) {
  SplineOptions o;
  o.mode = SplineOptions::Mode::kFixedLambda;
  o.lambda = lambda;
  return o;
}

TEST(QuinticSpline, InterpolatesExactlyWhenLambdaIsZero) {
  const auto t = Times(40, 0.02, 1.0);
  std::vector<double> y;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 5.0);
  for (double ti : t) y.push_back(100 * std::sin(3 * ti) + noise(rng));
  const auto s = QuinticSpline::Fit(t, y, Fixed(0.0));
  ASSERT_TRUE(s.has_value());
  for (size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(s->Evaluate(t[i]), y[i], 1e-8) << i;
  EXPECT_DOUBLE_EQ(s->degrees_of_freedom(), 40.0);
}

TEST(QuinticSpline, ReproducesQuadraticsAtAnySmoothing) {
  // Quadratics lie in the null space of the third-derivative penalty.
  const auto t = Times(30, 0.01);
  std::vector<double> y;
  for (double ti : t) y.push_back(2.0 - 3.0 * ti + 40.0 * ti * ti);
  // The band solve loses digits as lambda grows (its condition grows like
  // lambda): at the top of the GCV range, 1e7, about 1e-6 of the value.
  for (double lambda : {0.0, 1e-2, 1e3, 1e7}) {
    const double tol = lambda > 1e6 ? 1e-5 : 1e-7;
    const auto s = QuinticSpline::Fit(t, y, Fixed(lambda));
    ASSERT_TRUE(s.has_value());
    for (double x = 0.0; x <= 0.29; x += 0.0137) {
      EXPECT_NEAR(s->Evaluate(x), 2.0 - 3.0 * x + 40.0 * x * x, tol) << lambda;
      EXPECT_NEAR(s->Evaluate(x, 1), -3.0 + 80.0 * x, 1e4 * tol) << lambda;
      EXPECT_NEAR(s->Evaluate(x, 2), 80.0, 1e6 * tol) << lambda;
    }
  }
}

TEST(QuinticSpline, InterpolantConvergesToSmoothFunctionBetweenSamples) {
  const auto t = Times(101, 0.01);
  std::vector<double> y;
  for (double ti : t) y.push_back(std::sin(2 * M_PI * ti));
  const auto s = QuinticSpline::Fit(t, y, Fixed(0.0));
  ASSERT_TRUE(s.has_value());
  for (double x = 0.1; x < 0.9; x += 0.00731) {
    EXPECT_NEAR(s->Evaluate(x), std::sin(2 * M_PI * x), 1e-7);
    EXPECT_NEAR(s->Evaluate(x, 1), 2 * M_PI * std::cos(2 * M_PI * x), 1e-5);
  }
}

TEST(QuinticSpline, GcvRemovesMostOfTheNoise) {
  // 0.3 px of noise on a smooth 50 fps trajectory: GCV should smooth it to
  // well below the raw noise without flattening the motion.
  const auto t = Times(250, 0.02);
  double raw_sq = 0.0, fit_sq = 0.0;
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<double> y, truth;
  for (double ti : t) {
    truth.push_back(300 + 200 * std::sin(2.0 * ti) + 50 * std::cos(5.0 * ti));
    y.push_back(truth.back() + noise(rng));
  }
  const auto s = QuinticSpline::Fit(t, y, SplineOptions{});
  ASSERT_TRUE(s.has_value());
  for (size_t i = 10; i + 10 < t.size(); ++i) {
    raw_sq += (y[i] - truth[i]) * (y[i] - truth[i]);
    fit_sq += (s->Evaluate(t[i]) - truth[i]) * (s->Evaluate(t[i]) - truth[i]);
  }
  EXPECT_LT(std::sqrt(fit_sq / raw_sq), 0.5);
  EXPECT_GT(s->degrees_of_freedom(), 5.0);
  EXPECT_LT(s->degrees_of_freedom(), 100.0);
  EXPECT_NEAR(s->rms_residual(), 0.3, 0.06);
}

TEST(QuinticSpline, RejectsBadSamples) {
  EXPECT_FALSE(QuinticSpline::Fit({0.0, 1.0}, {1.0, 2.0}, SplineOptions{}).has_value());
  EXPECT_FALSE(QuinticSpline::Fit({0.0, 1.0, 1.0, 2.0}, {1, 2, 3, 4}, SplineOptions{}).has_value());
  EXPECT_FALSE(QuinticSpline::Fit({0.0, 1.0, 2.0}, {1, NAN, 3}, SplineOptions{}).has_value());
  EXPECT_FALSE(QuinticSpline::Fit({0.0, 1.0, 2.0}, {1, 2, 3}, Fixed(-1.0)).has_value());
}

TEST(QuinticSpline, NonUniformSpacingInterpolates) {
  std::vector<double> t = {0.0, 0.013, 0.05, 0.051, 0.09, 0.12, 0.2, 0.21, 0.3};
  std::vector<double> y;
  for (double ti : t) y.push_back(std::exp(ti * 3));
  const auto s = QuinticSpline::Fit(t, y, Fixed(0.0));
  ASSERT_TRUE(s.has_value());
  for (size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(s->Evaluate(t[i]), y[i], 1e-9);
  double v, d;
  s->EvaluateWithSlope(0.15, &v, &d);
  EXPECT_NEAR(v, s->Evaluate(0.15), 1e-12);
  EXPECT_NEAR(d, s->Evaluate(0.15, 1), 1e-9);
  EXPECT_NEAR(v, std::exp(0.45), 1e-3);
}

// The smoothing spline's normal equations (B'B + lambda Omega) c = B'y give
// c'B'(y - Bc) = lambda c'Omega c: sum_i f(t_i) (y_i - f(t_i)) =
// lambda h^5 integral f'''(t)^2 dt. Both sides from the fitted spline alone
// (f''' is quadratic on each interval, so 3-point Gauss-Legendre integrates
// its square exactly): a check of the penalty and the solve together.
TEST(QuinticSpline, SatisfiesItsNormalEquationsOnUnevenTimes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.4, 0.4);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::vector<double> t, y;
  for (int i = 0; i < 120; ++i) {
    t.push_back(0.02 * (i + jitter(rng)));
    y.push_back(50 * std::sin(4 * t.back()) + 10 * std::cos(11 * t.back()) + noise(rng));
  }
  const double h = (t.back() - t.front()) / (t.size() - 1);
  const double gauss_x[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
  const double gauss_w[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  for (double lambda : {0.1, 10.0, 1e3}) {
    const auto s = QuinticSpline::Fit(t, y, Fixed(lambda));
    ASSERT_TRUE(s.has_value());
    double data_side = 0.0, penalty = 0.0;
    for (size_t i = 0; i < t.size(); ++i) data_side += s->Evaluate(t[i]) * (y[i] - s->Evaluate(t[i]));
    for (size_t j = 0; j + 1 < t.size(); ++j) {
      const double half = 0.5 * (t[j + 1] - t[j]), middle = 0.5 * (t[j + 1] + t[j]);
      for (int g = 0; g < 3; ++g)
        penalty += gauss_w[g] * half * std::pow(s->Evaluate(middle + half * gauss_x[g], 3), 2);
    }
    EXPECT_NEAR(data_side, lambda * std::pow(h, 5) * penalty, 1e-6 * std::abs(data_side)) << lambda;
  }
}

TEST(QuinticSpline, FitEachGivesEachCoordinateItsOwnFit) {
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<double> t, u, v, w, bad;
  for (int i = 0; i < 200; ++i) {
    t.push_back(0.01 * i);
    u.push_back(300 + 100 * std::sin(3 * t.back()) + noise(rng));
    v.push_back(200 + 80 * std::cos(2 * t.back()) + noise(rng));
    w.push_back(0.5 + 0.5 * (i % 3));
    bad.push_back(i == 50 ? NAN : u.back());
  }
  const auto each = QuinticSpline::FitEach(t, {&u, &v, &bad}, SplineOptions{}, w);
  ASSERT_EQ(each.size(), 3u);
  ASSERT_TRUE(each[0] && each[1]);
  EXPECT_FALSE(each[2].has_value());
  const auto fu = QuinticSpline::Fit(t, u, SplineOptions{}, w), fv = QuinticSpline::Fit(t, v, SplineOptions{}, w);
  EXPECT_EQ(each[0]->lambda(), fu->lambda());
  EXPECT_EQ(each[1]->lambda(), fv->lambda());
  EXPECT_NE(each[0]->lambda(), each[1]->lambda());
  for (double x = 0.0; x <= 1.99; x += 0.0173) {
    EXPECT_EQ(each[0]->Evaluate(x), fu->Evaluate(x));
    EXPECT_EQ(each[1]->Evaluate(x, 1), fv->Evaluate(x, 1));
  }
}

}  // namespace
}  // namespace dltsync
