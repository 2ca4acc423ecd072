#include "dltsync/sync/offset_bound.h"

#include <ceres/jet.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace dltsync {
namespace {

constexpr size_t kMinControlPoints = 6;  // per camera, to fix the gauge (header)

using Jacobian23 = Eigen::Matrix<double, 2, 3>;
using ParameterJacobian = Eigen::Matrix<double, 2, Eigen::Dynamic>;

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

// d Project / d (L1..L11, L12..) at x, exactly: the ideal position's
// derivative in closed form, carried into the observed image through the
// correction o + c(o; theta) = u*(theta), so that
// (I + dc/do) do/dtheta = du*/dtheta - dc/dtheta (dlt_types.h).
ParameterJacobian DltParameterJacobian(const Dlt& dlt, const Eigen::Vector3d& x) {
  const int p = dlt.parameter_count();
  ParameterJacobian ideal = ParameterJacobian::Zero(2, p);
  const Eigen::Vector2d u = dlt.ProjectIdeal(x);
  const double w = dlt.L[8] * x.x() + dlt.L[9] * x.y() + dlt.L[10] * x.z() + 1.0;
  for (int a = 0; a < 3; ++a) {
    ideal(0, a) = x[a] / w, ideal(1, 4 + a) = x[a] / w;
    ideal(0, 8 + a) = -u.x() * x[a] / w, ideal(1, 8 + a) = -u.y() * x[a] / w;
  }
  ideal(0, 3) = ideal(1, 7) = 1.0 / w;
  if (dlt.distortion_terms == 0) return ideal;
  using Jet = ceres::Jet<double, 16>;
  const Eigen::Vector2d o = dlt.Project(x);
  Jet l[11], d[5], cu, cv;
  for (int k = 0; k < 11; ++k) l[k] = Jet(dlt.L[k], k);
  for (int k = 0; k < 5; ++k) d[k] = Jet(dlt.D[k], 11 + k);
  DltDistortionCorrection(l, d, dlt.distortion_terms, Jet(o.x()), Jet(o.y()), &cu, &cv);
  double du, dv, dc_do[4];
  DltDistortionCorrection(dlt.L.data(), dlt.D.data(), dlt.distortion_terms, o.x(), o.y(), &du, &dv, dc_do);
  Eigen::Matrix2d a;
  a << 1.0 + dc_do[0], dc_do[1], dc_do[2], 1.0 + dc_do[3];
  for (int k = 0; k < p; ++k) ideal(0, k) -= cu.v[k], ideal(1, k) -= cv.v[k];
  return a.inverse() * ideal;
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

// Where each unknown shared by every marker sits in the information matrix:
// camera c's offset at c, its line time at cameras + c, and, with the
// calibration free, its DLT parameters from dlt_first[c] on.
struct SharedLayout {
  int cameras = 0, size = 0;
  std::vector<int> dlt_first, dlt_count;

  SharedLayout(const std::vector<Dlt>& dlts, bool calibration_free)
      : cameras(static_cast<int>(dlts.size())), size(2 * cameras) {
    for (const Dlt& dlt : dlts) {
      dlt_first.push_back(size);
      dlt_count.push_back(calibration_free ? dlt.parameter_count() : 0);
      size += dlt_count.back();
    }
  }
};

// One whitened observation's derivative with respect to the shared
// unknowns: (index, d u / d unknown) pairs.
using SharedRow = std::vector<std::pair<int, Eigen::Vector2d>>;

void AddDltColumns(const SharedLayout& layout, const std::vector<Dlt>& dlts, int camera, const Eigen::Vector3d& x,
                   double sigma, SharedRow* row) {
  if (layout.dlt_count[camera] == 0) return;
  const ParameterJacobian j = DltParameterJacobian(dlts[camera], x) / sigma;
  for (int k = 0; k < layout.dlt_count[camera]; ++k) row->emplace_back(layout.dlt_first[camera] + k, j.col(k));
}

// The shared block of one marker's Fisher information with its positions
// eliminated (Schur complement); adds to *before_elimination the same block
// before elimination (the scale for telling a singular one).
Eigen::MatrixXd MarkerInformation(const std::vector<Dlt>& dlts, const std::vector<double>& sigma_px, int reference,
                                  const BoundTrack& track, const SharedLayout& layout,
                                  Eigen::MatrixXd* before_elimination) {
  const int nc = layout.cameras, g = layout.size;
  const int k = static_cast<int>(track.ref_times_s.size());
  Eigen::MatrixXd schur = Eigen::MatrixXd::Zero(g, g);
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
  Eigen::MatrixXd xd = Eigen::MatrixXd::Zero(3 * k, g);
  Eigen::MatrixXd dd = Eigen::MatrixXd::Zero(g, g);
  const auto add_block = [&xx](int a, int b, const Eigen::Matrix3d& m) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) xx.emplace_back(3 * a + r, 3 * b + c, m(r, c));
  };
  // One observation: its position weights w over the nodes from first on,
  // its whitened d u / d X, and its shared row.
  const auto add_observation = [&](int first, int nodes, const double* w, const Jacobian23& j, const SharedRow& row) {
    for (const auto& [a, ca] : row)
      for (const auto& [b, cb] : row) dd(a, b) += ca.dot(cb);
    for (int a = 0; a < nodes; ++a) {
      for (const auto& [index, column] : row) xd.block<3, 1>(3 * (first + a), index) += w[a] * j.transpose() * column;
      for (int b = 0; b < nodes; ++b) add_block(first + a, first + b, w[a] * w[b] * (j.transpose() * j));
    }
  };
  for (int i = 0; i < k; ++i) {
    const double s = sigma_px[reference], one = 1.0;
    const Jacobian23 j = ProjectionJacobian(dlts[reference], track.positions[i]) / s;
    SharedRow row;
    if (run_end[i] - run_start[i] >= 4) {
      // d u / d the reference's line time: its node seen at row v is the
      // position l v after it, d u / d l = J x'(t_i) v.
      const int first = std::clamp(i - 1, run_start[i], run_end[i] - 4);
      double w[4], dw[4];
      LagrangeWeights(&track.ref_times_s[first], track.ref_times_s[i], w, dw);
      Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
      for (int a = 0; a < 4; ++a) velocity += dw[a] * track.positions[first + a];
      row.emplace_back(nc + reference, (j * velocity) * dlts[reference].Project(track.positions[i]).y());
    }
    AddDltColumns(layout, dlts, reference, track.positions[i], s, &row);
    add_observation(i, 1, &one, j, row);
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
      const Eigen::Vector2d row_offset = j * velocity;
      SharedRow row = {{c, row_offset}, {nc + c, row_offset * dlts[c].Project(x).y()}};
      AddDltColumns(layout, dlts, c, x, sigma_px[c], &row);
      add_observation(first, 4, w, j, row);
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
  *before_elimination += dd;
  return schur;
}

// The control points' information on each camera's DLT (header).
void AddControlPoints(const std::vector<Dlt>& dlts, const BoundCalibration& calibration, const SharedLayout& layout,
                      Eigen::MatrixXd* information) {
  for (int c = 0; c < layout.cameras && c < static_cast<int>(calibration.control_points.size()); ++c) {
    const double s = calibration.control_sigma_px[c];
    const int first = layout.dlt_first[c], count = layout.dlt_count[c];
    for (const Eigen::Vector3d& y : calibration.control_points[c]) {
      const ParameterJacobian j = DltParameterJacobian(dlts[c], y) / s;
      information->block(first, first, count, count) += j.transpose() * j;
    }
  }
}

// The timing unknowns' information with the DLT parameters eliminated
// (F_tt - F_tc F_cc^-1 F_ct); false when the DLTs are not determined.
bool EliminateCalibration(const Eigen::MatrixXd& information, const SharedLayout& layout, Eigen::MatrixXd* timing) {
  const int t = 2 * layout.cameras, n = layout.size - t;
  *timing = information.topLeftCorner(t, t);
  if (n == 0) return true;
  const Eigen::MatrixXd cc = information.bottomRightCorner(n, n);
  // Scaled to unit diagonal: DLT parameters differ in scale by 10^6.
  const Eigen::VectorXd scale = cc.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled = scale.asDiagonal() * cc * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (scaled + scaled.transpose()));
  if (eigen.eigenvalues().minCoeff() <= 1e-12 * eigen.eigenvalues().maxCoeff()) return false;
  const Eigen::MatrixXd tc = information.topRightCorner(t, n) * scale.asDiagonal();
  const Eigen::MatrixXd inverse =
      eigen.eigenvectors() * eigen.eigenvalues().cwiseInverse().asDiagonal() * eigen.eigenvectors().transpose();
  *timing -= tc * inverse * tc.transpose();
  return true;
}

}  // namespace

OffsetBound OffsetCramerRaoBound(const std::vector<Dlt>& dlts, const std::vector<double>& sigma_px, int reference,
                                 const std::vector<BoundTrack>& tracks, const BoundUnknowns& unknowns_given) {
  OffsetBound bound;
  const int nc = static_cast<int>(dlts.size());
  bound.offset_sd_s.assign(nc, std::numeric_limits<double>::infinity());
  if (nc < 2 || static_cast<int>(sigma_px.size()) != nc || reference < 0 || reference >= nc) return bound;
  bound.offset_sd_s[reference] = 0.0;
  const BoundCalibration* calibration = unknowns_given.calibration ? &*unknowns_given.calibration : nullptr;
  if (calibration && (static_cast<int>(calibration->control_points.size()) != nc ||
                      static_cast<int>(calibration->control_sigma_px.size()) != nc))
    return bound;
  // The gauge (header): the ridge that keeps one-camera positions regular
  // would otherwise fix it, and make any DLT look determined.
  if (calibration)
    for (int c = 0; c < nc; ++c)
      if (calibration->control_points[c].size() < kMinControlPoints) return bound;
  const SharedLayout layout(dlts, calibration != nullptr);
  Eigen::MatrixXd shared = Eigen::MatrixXd::Zero(layout.size, layout.size);
  Eigen::MatrixXd before_elimination = shared;
  for (const BoundTrack& track : tracks)
    shared += MarkerInformation(dlts, sigma_px, reference, track, layout, &before_elimination);
  if (calibration) AddControlPoints(dlts, *calibration, layout, &shared);
  Eigen::MatrixXd information;
  if (!EliminateCalibration(shared, layout, &information)) return bound;

  // The unknowns: every offset but the reference's (it is 0), and the free
  // line times (the reference's too); the offsets first.
  const std::vector<bool>& line_time_free = unknowns_given.line_time_free;
  std::vector<int> unknowns;
  for (int c = 0; c < nc; ++c)
    if (c != reference) unknowns.push_back(c);
  const int n = static_cast<int>(unknowns.size());
  for (int c = 0; c < nc; ++c)
    if (c < static_cast<int>(line_time_free.size()) && line_time_free[c]) unknowns.push_back(nc + c);
  const int m = static_cast<int>(unknowns.size());
  Eigen::MatrixXd f(m, m);
  double largest = 0.0;
  for (int a = 0; a < m; ++a) {
    if (a < n) largest = std::max(largest, before_elimination(unknowns[a], unknowns[a]));
    for (int b = 0; b < m; ++b) f(a, b) = information(unknowns[a], unknowns[b]);
  }
  // Each unknown scaled by its information before the positions were
  // eliminated (line times in s a row beside offsets in s): a tiny eigenvalue
  // then says that elimination left next to nothing of some combination.
  Eigen::VectorXd scale(m);
  for (int a = 0; a < m; ++a) {
    const double before = before_elimination(unknowns[a], unknowns[a]);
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
  bound.line_time_sd_s.assign(nc, 0.0);
  for (int a = n; a < m; ++a) bound.line_time_sd_s[unknowns[a] - nc] = std::sqrt(covariance(a, a));
  bound.determined = true;
  return bound;
}

}  // namespace dltsync
