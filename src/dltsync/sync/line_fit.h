// A straight line by weighted least squares:
//   y_i = intercept + slope (t_i - t0) + e_i,  e_i ~ N(0, sigma_i^2),
// the parameters' covariance (inverse normal matrix) and chi^2 with its
// degrees of freedom, for the clocks that lines through local offsets give
// (drift.h FitClock, slice.cc). Units: those of t and y.
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace dltsync {

struct LineFit {
  double intercept = 0.0, slope = 0.0;  // at time t0
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  double chi2 = 0.0;
  int dof = 0;
};

// The fit of t, y with weights 1 / sigma^2; slope 0 (and one parameter) when
// !free_slope. Preconditions: the sizes agree, at least as many points as
// parameters, and t not all t0 with a free slope.
LineFit FitLine(const std::vector<double>& t, const std::vector<double>& y, const std::vector<double>& sigma, double t0,
                bool free_slope);

}  // namespace dltsync
