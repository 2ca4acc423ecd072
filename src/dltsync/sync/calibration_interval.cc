#include "dltsync/sync/calibration_interval.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>

#include "dltsync/core/check.h"
#include "dltsync/core/parallel.h"
#include "dltsync/core/random_draws.h"
#include "dltsync/sync/joint_refinement.h"
#include "dltsync/sync/slice.h"

namespace dltsync {

double ControlPointNoisePx(const Dlt& dlt, const std::vector<ControlPointObservation>& points) {
  const int dof = 2 * static_cast<int>(points.size()) - dlt.parameter_count();
  if (dof <= 0) return 0.0;
  double sum_sq = 0.0;
  for (const ControlPointObservation& o : points) sum_sq += (dlt.Project(o.point_in_world) - o.uv_px).squaredNorm();
  return std::sqrt(sum_sq / dof);
}

namespace {

// The scene's reference points with the reference's planes from `dlts`.
SyncScene WithDlts(const SyncScene& scene, const std::vector<Dlt>& dlts) {
  SyncScene out = scene;
  out.dlts = &dlts;
  for (RefPoint& p : out.points) {
    double u, v, weight;
    if (scene.splines[scene.ref][p.marker]->Evaluate(p.t_ref, &u, &v, nullptr, nullptr, &weight))
      p.ref_planes = ObservationPlanes(dlts[scene.ref], u, v, weight);
  }
  return out;
}

// One replicate's DLTs: every camera recalibrated from its displaced points.
bool DisplacedCalibration(const std::vector<Dlt>& dlts,
                          const std::vector<std::vector<ControlPointObservation>>& control,
                          const std::vector<double>& noise_px, std::mt19937* rng, std::vector<Dlt>* out) {
  *out = dlts;
  for (size_t c = 0; c < dlts.size(); ++c) {
    std::normal_distribution<double> noise(0.0, noise_px[c]);
    std::vector<ControlPointObservation> displaced = control[c];
    for (ControlPointObservation& o : displaced) o.uv_px += DrawVector2(noise, *rng);
    CalibrateOptions options;
    options.parameters = dlts[c].parameter_count();
    if (options.parameters > 11) options.start = dlts[c];
    const DltCalibration k = CalibrateDlt(displaced, options);
    if (!k.ok()) return false;
    (*out)[c] = k.dlt;
  }
  return true;
}

// A matrix A with A A^T = covariance (positive semi-definite: the terms
// held have zero rows), from the eigen-decomposition of the correlation
// matrix S^-1 C S^-1, S the standard deviations: A = S V sqrt(Lambda). The
// coefficients' variances span some 36 orders of magnitude (L4 in px, D3 in
// px^-6), and decomposed as they stand, the rounding of the largest swamped
// the smallest: the draws moved D3 by 1e10 times its deviation, and the
// offsets' intervals came out seconds wide.
Eigen::MatrixXd SquareRoot(const Eigen::MatrixXd& covariance) {
  const Eigen::MatrixXd symmetric = 0.5 * (covariance + covariance.transpose());
  Eigen::VectorXd scale = symmetric.diagonal().cwiseMax(0.0).cwiseSqrt();
  for (Eigen::Index k = 0; k < scale.size(); ++k)
    if (scale(k) == 0.0) scale(k) = 1.0;
  const Eigen::MatrixXd correlation = scale.cwiseInverse().asDiagonal() * symmetric * scale.cwiseInverse().asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(correlation);
  return scale.asDiagonal() * eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

// One replicate's DLTs: every camera's coefficients displaced jointly by a
// draw from N(0, A A^T).
std::vector<Dlt> DrawnCalibration(const std::vector<Dlt>& dlts, const Eigen::MatrixXd& root, std::mt19937* rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd z(root.cols());
  for (Eigen::Index k = 0; k < z.size(); ++k) z(k) = unit(*rng);
  const Eigen::VectorXd step = root * z;
  std::vector<Dlt> out = dlts;
  for (size_t c = 0; c < out.size(); ++c) {
    const Eigen::Index at = kDltCoefficients * static_cast<Eigen::Index>(c);
    for (int k = 0; k < 11; ++k) out[c].L[k] += step(at + k);
    for (int k = 0; k < out[c].distortion_terms; ++k) out[c].D[k] += step(at + 11 + k);
  }
  return out;
}

// Every replicate's DLTs, in order from one generator: drawn from the
// refinement's covariance where there is one, else recalibrated from
// displaced control points (calibrated[b] = 0 where replicate b could not
// be).
void ReplicateCalibrations(const std::vector<Dlt>& dlts, const CalibrationUncertainty& calibration,
                           const SyncOptions& options, std::vector<std::vector<Dlt>>* replicates,
                           std::vector<char>* calibrated) {
  const size_t nc = dlts.size();
  std::mt19937 rng(options.seed);
  replicates->assign(kCalibrationReplicates, {});
  calibrated->assign(kCalibrationReplicates, 0);
  if (calibration.refined_covariance.size() > 0) {
    DLTSYNC_CHECK(calibration.refined_covariance.rows() == static_cast<Eigen::Index>(kDltCoefficients * nc))
        << calibration.refined_covariance.rows() << " covariance rows for " << nc << " cameras";
    const Eigen::MatrixXd root = SquareRoot(calibration.refined_covariance);
    for (int b = 0; b < kCalibrationReplicates; ++b) {
      (*replicates)[b] = DrawnCalibration(dlts, root, &rng);
      (*calibrated)[b] = 1;
    }
    return;
  }
  std::vector<double> noise_px(nc);
  for (size_t c = 0; c < nc; ++c) noise_px[c] = ControlPointNoisePx(dlts[c], calibration.control[c]);
  for (int b = 0; b < kCalibrationReplicates; ++b)
    (*calibrated)[b] = DisplacedCalibration(dlts, calibration.control, noise_px, &rng, &(*replicates)[b]);
}

}  // namespace

namespace {

// Each non-reference camera's slice as the search's last step fitted it
// (FitSlice at the mapping found, the others held there): the window that
// the replicates tabulate again. Empty where it does not pin the offset.
std::vector<Slice> BaseSlices(const SyncScene& scene, const std::vector<ClockMapping>& maps,
                              const SyncOptions& options) {
  std::vector<int> all_ids(scene.points.size()), all_cams(scene.num_cameras);
  for (size_t i = 0; i < all_ids.size(); ++i) all_ids[i] = static_cast<int>(i);
  for (int c = 0; c < scene.num_cameras; ++c) all_cams[c] = c;
  std::vector<Slice> base(scene.num_cameras);
  for (int c = 0; c < scene.num_cameras; ++c) {
    if (c == scene.ref) continue;
    Slice slice = FitSlice(scene, maps, all_cams, c, maps[c].offset_s, options, all_ids);
    if (slice.note.empty()) base[c] = std::move(slice);
  }
  return base;
}

// One replicate's estimates, as deviations from `maps`, into the sums: by
// the joint refinement where the search refined jointly, else each offset
// by its hyperbola on its base slice's window and points (the window the
// search settled on: searching it again for each replicate cost two to four
// tabulations where one does; the deviations' spread is the share, so the
// window's own choice is left out of it).
struct ShareSums {
  std::vector<Eigen::Vector3d> sum, sum_sq;  // offset, rate, line time
  std::vector<int> count;
};
void AddReplicate(const SyncScene& displaced, const std::vector<ClockMapping>& maps, const std::vector<Slice>& base,
                  const SyncOptions& options, ShareSums* sums) {
  const int nc = displaced.num_cameras;
  const auto add = [&](int c, const Eigen::Vector3d& d) {
    sums->sum[c] += d;
    sums->sum_sq[c] += d.cwiseProduct(d);
    ++sums->count[c];
  };
  if (options.free_rate || options.AnyLineTimeFree()) {
    std::vector<ClockMapping> replicate = maps;
    std::string message;
    if (!RefineJointly(displaced, options, &replicate, &message)) return;
    for (int c = 0; c < nc; ++c)
      add(c, {replicate[c].offset_s - maps[c].offset_s, replicate[c].rate - maps[c].rate,
              replicate[c].line_time_s - maps[c].line_time_s});
    return;
  }
  std::vector<int> all_cams(nc);
  for (int c = 0; c < nc; ++c) all_cams[c] = c;
  for (int c = 0; c < nc; ++c) {
    if (c == displaced.ref || base[c].point_ids.empty()) continue;
    const std::vector<double>& grid = base[c].grid_s;
    const Slice slice = TabulateSlice(displaced, maps, all_cams, c, grid[kSliceGridPoints / 2],
                                      0.5 * (grid.back() - grid.front()), base[c].point_ids);
    if (slice.fit.ok) add(c, {slice.fit.t0_s - maps[c].offset_s, 0.0, 0.0});
  }
}

}  // namespace

std::vector<CalibrationShare> CalibrationShares(const SyncScene& scene, const CalibrationUncertainty& calibration,
                                                const std::vector<ClockMapping>& maps, const SyncOptions& options) {
  const int nc = scene.num_cameras;
  // The replicates' calibrations in order, then their solves over the
  // cores, each into its own sums: the same replicates as one after another.
  std::vector<std::vector<Dlt>> replicates;
  std::vector<char> calibrated;
  ReplicateCalibrations(*scene.dlts, calibration, options, &replicates, &calibrated);
  const ShareSums zero{std::vector<Eigen::Vector3d>(nc, Eigen::Vector3d::Zero()),
                       std::vector<Eigen::Vector3d>(nc, Eigen::Vector3d::Zero()), std::vector<int>(nc, 0)};
  std::vector<ShareSums> each(kCalibrationReplicates, zero);
  const std::vector<Slice> base =
      options.free_rate || options.AnyLineTimeFree() ? std::vector<Slice>() : BaseSlices(scene, maps, options);
  ParallelFor(kCalibrationReplicates, [&](size_t b, unsigned) {
    if (calibrated[b]) AddReplicate(WithDlts(scene, replicates[b]), maps, base, options, &each[b]);
  });
  ShareSums sums = zero;
  for (const ShareSums& one : each)
    for (int c = 0; c < nc; ++c) {
      sums.sum[c] += one.sum[c];
      sums.sum_sq[c] += one.sum_sq[c];
      sums.count[c] += one.count[c];
    }
  std::vector<CalibrationShare> shares(nc);
  for (int c = 0; c < nc; ++c) {
    if (c == scene.ref && !options.LineTimeFree(c)) continue;
    const int n = sums.count[c];
    Eigen::Vector3d sd = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    if (2 * n >= kCalibrationReplicates) {
      const Eigen::Vector3d mean = sums.sum[c] / n;
      sd = ((sums.sum_sq[c] - n * mean.cwiseProduct(mean)) / (n - 1)).cwiseMax(0.0).cwiseSqrt();
    }
    shares[c].offset_s = c == scene.ref ? 0.0 : sd(0);
    shares[c].rate = options.free_rate && c != scene.ref ? sd(1) : 0.0;
    shares[c].line_time_s = options.LineTimeFree(c) ? sd(2) : 0.0;
  }
  return shares;
}

namespace {

// [lo, hi] about x, each half-width h made sqrt(h^2 + (1.96 sigma)^2).
void Widen(double x, double sigma, double* interval) {
  const double extra = 1.96 * sigma;
  interval[0] = x - std::hypot(x - interval[0], extra);
  interval[1] = x + std::hypot(interval[1] - x, extra);
}

}  // namespace

void WidenIntervals(const std::vector<CalibrationShare>& shares, SyncResult* result) {
  for (size_t c = 0; c < result->cameras.size() && c < shares.size(); ++c) {
    CameraSync& cs = result->cameras[c];
    if (!cs.is_reference) Widen(cs.offset_s, shares[c].offset_s, cs.ci95_s);
    if (!cs.is_reference && std::isfinite(cs.rate_ci95[0]) && shares[c].rate != 0.0)
      Widen(cs.rate, shares[c].rate, cs.rate_ci95);
    if (cs.line_time_estimated && std::isfinite(cs.line_time_ci95[0]) && shares[c].line_time_s != 0.0)
      Widen(cs.line_time_s, shares[c].line_time_s, cs.line_time_ci95);
  }
}

}  // namespace dltsync
