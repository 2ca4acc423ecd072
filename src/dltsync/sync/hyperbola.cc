#include "dltsync/sync/hyperbola.h"

#include <Eigen/Dense>
#include <cmath>

namespace dltsync {

HyperbolaFit FitHyperbola(const std::vector<double>& t_s, const std::vector<double>& r_squared) {
  HyperbolaFit fit;
  const int n = static_cast<int>(t_s.size());
  if (n < 3 || r_squared.size() != t_s.size()) return fit;
  // Centre and scale t so the 3x3 system is well conditioned.
  double centre = 0.0;
  for (double t : t_s) centre += t;
  centre /= n;
  double scale = 0.0;
  for (double t : t_s) scale = std::max(scale, std::abs(t - centre));
  if (!(scale > 0.0)) return fit;
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    const double x = (t_s[i] - centre) / scale;
    a.row(i) << x * x, x, 1.0;
    b(i) = r_squared[i];
  }
  const Eigen::Vector3d c = a.colPivHouseholderQr().solve(b);
  if (!(c(0) > 0.0) || !std::isfinite(c(0))) return fit;
  const double x0 = -c(1) / (2.0 * c(0));
  fit.t0_s = centre + scale * x0;
  fit.k = std::sqrt(c(0)) / scale;
  fit.sigma = std::sqrt(std::max(0.0, c(2) - c(1) * c(1) / (4.0 * c(0))));
  fit.ok = std::isfinite(fit.t0_s);
  return fit;
}

}  // namespace dltsync
