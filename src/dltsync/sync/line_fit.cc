#include "dltsync/sync/line_fit.h"

namespace dltsync {

LineFit FitLine(const std::vector<double>& t, const std::vector<double>& y, const std::vector<double>& sigma, double t0,
                bool free_slope) {
  const int n = static_cast<int>(t.size()), p = free_slope ? 2 : 1;
  Eigen::MatrixXd a(n, p);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    a(i, 0) = 1.0 / sigma[i];
    if (free_slope) a(i, 1) = (t[i] - t0) / sigma[i];
    b(i) = y[i] / sigma[i];
  }
  const Eigen::MatrixXd normal_inverse = (a.transpose() * a).inverse();
  const Eigen::VectorXd x = normal_inverse * a.transpose() * b;
  LineFit fit;
  fit.intercept = x(0);
  fit.covariance.topLeftCorner(p, p) = normal_inverse;
  if (free_slope) fit.slope = x(1);
  fit.chi2 = (a * x - b).squaredNorm();
  fit.dof = n - p;
  return fit;
}

}  // namespace dltsync
