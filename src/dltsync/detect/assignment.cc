#include "dltsync/detect/assignment.h"

#include <algorithm>
#include <limits>

namespace dltsync {

std::vector<int> MinCostAssignment(const Eigen::MatrixXd& cost, double forbidden) {
  const int rows = static_cast<int>(cost.rows()), cols = static_cast<int>(cost.cols());
  std::vector<int> result(rows, -1);
  if (rows == 0 || cols == 0) return result;
  // The method assigns every row of an n x m problem with n <= m: pad the
  // columns with dummies (cost `forbidden`) so that every row can be placed.
  const int n = rows, m = cols + rows;
  const auto c = [&](int i, int j) { return j < cols ? std::min(cost(i, j), forbidden) : forbidden; };
  const double inf = std::numeric_limits<double>::infinity();
  // 1-based potentials u (rows), v (columns); p[j]: the row in column j; way: the
  // augmenting path's previous column.
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(m + 1, inf);
    std::vector<char> used(m + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = c(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) minv[j] = cur, way[j] = j0;
        if (minv[j] < delta) delta = minv[j], j1 = j;
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j])
          u[p[j]] += delta, v[j] -= delta;
        else
          minv[j] -= delta;
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= cols; ++j)
    if (p[j] != 0 && cost(p[j] - 1, j - 1) < forbidden) result[p[j] - 1] = j - 1;
  return result;
}

}  // namespace dltsync
