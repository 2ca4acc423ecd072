// The hyperbola of the method near the true offset (Yeadon & King):
//   R(t)^2 = sigma^2 + k^2 (t - t0)^2
// R is the global RMS distance (object units) at offset t (s). R^2 is a
// quadratic in t, so the fit is linear least squares on c2 t^2 + c1 t + c0:
//   k^2 = c2,  t0 = -c1 / (2 c2),  sigma^2 = c0 - c1^2 / (4 c2).
// Returns ok = false when the curve opens downward or is flat (c2 <= 0).
#pragma once

#include <vector>

namespace dltsync {

struct HyperbolaFit {
  bool ok = false;
  double t0_s = 0.0;
  double sigma = 0.0;  // object units; 0 if the fit's minimum is below zero
  double k = 0.0;      // object units per second
};

// t_s: offsets; r_squared: R^2 at each. At least 3 distinct offsets.
HyperbolaFit FitHyperbola(const std::vector<double>& t_s, const std::vector<double>& r_squared);

}  // namespace dltsync
