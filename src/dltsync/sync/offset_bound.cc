#include "dltsync/sync/offset_bound.h"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <limits>

namespace dltsync {
namespace {

using Jacobian23 = Eigen::Matrix<double, 2, 3>;

// d Project / d X by central differences (Project inverts any distortion
// terms iteratively, so it has no closed-form derivative).
Jacobian23 ProjectionJacobian(const Dlt& dlt, const Eigen::Vector3d& x) {
  Jacobian23 j;
  const double h = 1e-5 * (1.0 + x.norm());
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3d lo = x, hi = x;
    lo[a] -= h, hi[a] += h;
    j.col(a) = (dlt.Project(hi) - dlt.Project(lo)) / (2.0 * h);
  }
  return j;
}

// Lagrange weights and their time derivatives at t for the 4 nodes t[0..3].
void LagrangeWeights(const double* t, double x, double w[4], double dw[4]) {
  for (int j = 0; j < 4; ++j) {
    double denom = 1.0, num = 1.0, dnum = 0.0;
    for (int m = 0; m < 4; ++m) {
      if (m == j) continue;
      denom *= t[j] - t[m];
      // d/dx of prod (x - t_m): sum over the factor left out.
      dnum = dnum * (x - t[m]) + num;
      num *= x - t[m];
    }
    w[j] = num / denom;
    dw[j] = dnum / denom;
  }
}

// The timing block of one marker's Fisher information with its positions
// eliminated (Schur complement): 2 * cameras square, camera c's offset at c
// and its line time at cameras + c; adds to *offset_only the same block
// before elimination (the scale for telling a singular one).
Eigen::MatrixXd MarkerInformation(const std::vector<Dlt>& dlts, const std::vector<double>& sigma_px, int reference,
                                  const BoundTrack& track, Eigen::MatrixXd* offset_only) {
  const int nc = static_cast<int>(dlts.size());
  const int k = static_cast<int>(track.ref_times_s.size());
  Eigen::MatrixXd schur = Eigen::MatrixXd::Zero(2 * nc, 2 * nc);
  if (k < 4 || static_cast<int>(track.positions.size()) != k) return schur;

  // Runs of the reference track without gaps (a gap: over 1.5 periods).
  std::vector<double> steps;
  for (int i = 1; i < k; ++i) steps.push_back(track.ref_times_s[i] - track.ref_times_s[i - 1]);
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  const double period = steps[steps.size() / 2];
  std::vector<int> run_start(k), run_end(k);  // [start, end) of the run holding node i
  for (int i = 0; i < k;) {
    int j = i + 1;
    while (j < k && track.ref_times_s[j] - track.ref_times_s[j - 1] <= 1.5 * period) ++j;
    for (int m = i; m < j; ++m) run_start[m] = i, run_end[m] = j;
    i = j;
  }

  std::vector<Eigen::Triplet<double>> xx;
  Eigen::MatrixXd xd = Eigen::MatrixXd::Zero(3 * k, 2 * nc);
  Eigen::MatrixXd dd = Eigen::MatrixXd::Zero(2 * nc, 2 * nc);
  const auto add_block = [&xx](int a, int b, const Eigen::Matrix3d& m) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) xx.emplace_back(3 * a + r, 3 * b + c, m(r, c));
  };
  for (int i = 0; i < k; ++i) {
    const double s = sigma_px[reference];
    const Jacobian23 j = ProjectionJacobian(dlts[reference], track.positions[i]) / s;
    add_block(i, i, j.transpose() * j);
  }
  for (int c = 0; c < nc; ++c) {
    if (c == reference || c >= static_cast<int>(track.seen_at_s.size())) continue;
    for (double t : track.seen_at_s[c]) {
      const auto after = std::upper_bound(track.ref_times_s.begin(), track.ref_times_s.end(), t);
      const int i = static_cast<int>(after - track.ref_times_s.begin()) - 1;  // node at or before t
      if (i < 0 || i + 1 >= k || run_end[i] <= i + 1) continue;               // outside a run
      if (run_end[i] - run_start[i] < 4) continue;
      const int first = std::clamp(i - 1, run_start[i], run_end[i] - 4);
      double w[4], dw[4];
      LagrangeWeights(&track.ref_times_s[first], t, w, dw);
      Eigen::Vector3d x = Eigen::Vector3d::Zero(), velocity = Eigen::Vector3d::Zero();
      for (int a = 0; a < 4; ++a)
        x += w[a] * track.positions[first + a], velocity += dw[a] * track.positions[first + a];
      const Jacobian23 j = ProjectionJacobian(dlts[c], x) / sigma_px[c];
      // d u / d offset, and d u / d line time = the same times the row seen.
      const Eigen::Vector2d row_offset = j * velocity, row_line = row_offset * dlts[c].Project(x).y();
      dd(c, c) += row_offset.squaredNorm();
      dd(c, nc + c) += row_offset.dot(row_line);
      dd(nc + c, c) += row_offset.dot(row_line);
      dd(nc + c, nc + c) += row_line.squaredNorm();
      for (int a = 0; a < 4; ++a) {
        xd.block<3, 1>(3 * (first + a), c) += w[a] * j.transpose() * row_offset;
        xd.block<3, 1>(3 * (first + a), nc + c) += w[a] * j.transpose() * row_line;
        for (int b = 0; b < 4; ++b) add_block(first + a, first + b, w[a] * w[b] * (j.transpose() * j));
      }
    }
  }
  Eigen::SparseMatrix<double> fxx(3 * k, 3 * k);
  fxx.setFromTriplets(xx.begin(), xx.end());
  // Positions seen by one camera only are not determined (rank 2); a ridge
  // far below the information of any observation keeps the solve regular
  // without informing the offsets.
  double mean_diagonal = 0.0;
  for (int i = 0; i < 3 * k; ++i) mean_diagonal += fxx.coeff(i, i);
  mean_diagonal /= 3 * k;
  Eigen::SparseMatrix<double> ridge(3 * k, 3 * k);
  ridge.setIdentity();
  fxx += (1e-10 * mean_diagonal) * ridge;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(fxx);
  if (solver.info() != Eigen::Success) return schur;
  const Eigen::MatrixXd z = solver.solve(xd);
  schur = dd - xd.transpose() * z;
  *offset_only += dd;
  return schur;
}

}  // namespace

OffsetBound OffsetCramerRaoBound(const std::vector<Dlt>& dlts, const std::vector<double>& sigma_px, int reference,
                                 const std::vector<BoundTrack>& tracks, const std::vector<bool>& line_time_free) {
  OffsetBound bound;
  const int nc = static_cast<int>(dlts.size());
  bound.offset_sd_s.assign(nc, std::numeric_limits<double>::infinity());
  if (nc < 2 || static_cast<int>(sigma_px.size()) != nc || reference < 0 || reference >= nc) return bound;
  bound.offset_sd_s[reference] = 0.0;
  Eigen::MatrixXd information = Eigen::MatrixXd::Zero(2 * nc, 2 * nc);
  Eigen::MatrixXd offset_only = information;
  for (const BoundTrack& track : tracks)
    information += MarkerInformation(dlts, sigma_px, reference, track, &offset_only);

  // The unknowns: every offset but the reference's (it is 0), and the free
  // line times of the other cameras; the offsets first.
  std::vector<int> unknowns;
  for (int c = 0; c < nc; ++c)
    if (c != reference) unknowns.push_back(c);
  const int n = static_cast<int>(unknowns.size());
  for (int c = 0; c < nc; ++c)
    if (c != reference && c < static_cast<int>(line_time_free.size()) && line_time_free[c]) unknowns.push_back(nc + c);
  const int m = static_cast<int>(unknowns.size());
  Eigen::MatrixXd f(m, m);
  double largest = 0.0;
  for (int a = 0; a < m; ++a) {
    if (a < n) largest = std::max(largest, offset_only(unknowns[a], unknowns[a]));
    for (int b = 0; b < m; ++b) f(a, b) = information(unknowns[a], unknowns[b]);
  }
  // Each unknown scaled by its information before the positions were
  // eliminated (line times in s a row beside offsets in s): a tiny eigenvalue
  // then says that elimination left next to nothing of some combination.
  Eigen::VectorXd scale(m);
  for (int a = 0; a < m; ++a) {
    const double before = offset_only(unknowns[a], unknowns[a]);
    scale(a) = before > 0.0 ? 1.0 / std::sqrt(before) : 1.0;
  }
  f = scale.asDiagonal() * f * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (f + f.transpose()));
  if (largest <= 0.0 || eigen.eigenvalues().minCoeff() <= 1e-9) return bound;
  const Eigen::MatrixXd covariance =
      scale.asDiagonal() *
      (eigen.eigenvectors() * eigen.eigenvalues().cwiseInverse().asDiagonal() * eigen.eigenvectors().transpose()) *
      scale.asDiagonal();
  // A bound wider than the recording says nothing: the motion (still
  // markers, say) does not pin the offset down.
  double first = std::numeric_limits<double>::infinity(), last = -first;
  for (const BoundTrack& track : tracks)
    if (!track.ref_times_s.empty())
      first = std::min(first, track.ref_times_s.front()), last = std::max(last, track.ref_times_s.back());
  for (int a = 0; a < n; ++a)
    if (!(std::sqrt(covariance(a, a)) < last - first)) return bound;
  for (int a = 0; a < n; ++a) bound.offset_sd_s[unknowns[a]] = std::sqrt(covariance(a, a));
  bound.determined = true;
  return bound;
}

}  // namespace dltsync
