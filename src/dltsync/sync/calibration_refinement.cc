#include "dltsync/sync/calibration_refinement.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <set>

#include "dltsync/core/check.h"
#include "dltsync/core/rolling_shutter.h"
#include "dltsync/sync/calibration_interval.h"
#include "dltsync/sync/camera_loader.h"
#include "dltsync/sync/residual_noise.h"

namespace dltsync {
namespace {

// The image residuals' robust loss: soft L1 (Ceres' SoftLOneLoss, a smooth
// Huber) at 3 sigma. Huber's kink stalled Levenberg-Marquardt on the
// rendered tumbles (100 iterations, the cost still falling by 6e-7 of
// itself each); with a continuous second derivative they converge in 30.
constexpr double kRobustWhitened = 3.0;
constexpr int kHeldOutFoldsBA = 2;
// The held-out check refuses a refinement whose held-out squared errors
// rose by more than this many standard errors of their paired change.
constexpr double kMaxHeldOutWorseningSd = 2.0;
constexpr double kMinPixelSigma = 1e-3;
// Without control points: the held-out blocks of moving-marker points, s,
// and how many anchor points hold the given DLTs' frame.
constexpr double kHeldOutBlockS = 0.25;
constexpr size_t kAnchorPoints = 100;

inline double ScalarPart(double x) { return x; }
template <typename T, int N>
double ScalarPart(const ceres::Jet<T, N>& x) {
  return x.a;
}

// The image noise, px per coordinate, of the two kinds of observation: the
// control points' medians (set by the static tags' systematic errors) and
// the moving markers' detections (DetectionNoisePx: their splines' values
// are smoothed, but weighted by the detections' noise they carry what the
// detections did).
struct PixelNoise {
  double control_px = 1.0;
  double moving_px = 1.0;
};

// The distortion terms are unknowns here in units of kDistortionScalePx
// (D1 of r^2 per (1000 px)^2, ..., D4 and D5 per 1000 px), so that their
// Jacobian's columns are of the size of the others': in px^-6, D3's column
// stood some 1e17 times D1's, and the covariance's rank test (sparse QR,
// whose tolerance is relative to the largest column) took the columns of
// D2..D5 for zero.
// kDistortionScale[k]: kDistortionScalePx to the power of px in term k's
// unit (px^-2, px^-4, px^-6, px^-1, px^-1: dlt_types.h).
constexpr double kDistortionScalePx = 1000.0;
constexpr std::array<double, 5> kDistortionScale = {1e6, 1e12, 1e18, 1e3, 1e3};

// Projection minus undistorted observation, in the ideal image, whitened.
// D_scaled: the distortion terms in units of kDistortionScalePx.
template <typename T>
void IdealImageResidual(const T* L, const T* D_scaled, int terms, const T& u_obs, const T& v_obs, const T* x,
                        double inv_sigma, T* residual) {
  T u = u_obs, v = v_obs;
  if (terms > 0) {
    T D[5], du, dv;
    for (int k = 0; k < 5; ++k) D[k] = D_scaled[k] / kDistortionScale[k];
    DltDistortionCorrection(L, D, terms, u_obs, v_obs, &du, &dv);
    u += du;
    v += dv;
  }
  const T w = L[8] * x[0] + L[9] * x[1] + L[10] * x[2] + T(1.0);
  residual[0] = ((L[0] * x[0] + L[1] * x[1] + L[2] * x[2] + L[3]) / w - u) * inv_sigma;
  residual[1] = ((L[4] * x[0] + L[5] * x[1] + L[6] * x[2] + L[7]) / w - v) * inv_sigma;
}

// An image position that does not move with the timing: a control point's
// median, or the reference camera's spline at its own frame time (times
// sqrt of its weight, as every moving marker's residual: objective.h).
struct FixedObservationCost {
  double u, v;
  int terms;
  const double* inv_sigma;
  double scale = 1.0;
  template <typename T>
  bool operator()(const T* L, const T* D, const T* x, T* residual) const {
    IdealImageResidual(L, D, terms, T(u), T(v), x, *inv_sigma * scale, residual);
    return true;
  }
};

// Another camera's spline at t_cam = (t_ref - offset) / (1 + ppm 1e-6),
// linearised at the current t_cam (exact value and first derivative; a step
// that leaves the run is evaluated on its end tangent, as joint_refinement.cc).
struct TimedObservationCost {
  const TrackSpline::Run* run;
  double t_ref;
  int terms;
  const double* inv_sigma;
  template <typename T>
  bool operator()(const T* L, const T* D, const T* offset, const T* ppm, const T* x, T* residual) const {
    const T t = (T(t_ref) - offset[0]) / (T(1.0) + ppm[0] * 1e-6);
    const double t0 = std::clamp(ScalarPart(t), run->u.t_begin(), run->u.t_end());
    double u0, du, v0, dv;
    run->u.EvaluateWithSlope(t0, &u0, &du);
    run->v.EvaluateWithSlope(t0, &v0, &dv);
    IdealImageResidual(L, D, terms, T(u0) + du * (t - t0), T(v0) + dv * (t - t0), x,
                       *inv_sigma * std::sqrt(run->WeightAt(t0)), residual);
    return true;
  }
};

struct SurveyCost {
  Eigen::Vector3d surveyed;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* x, T* residual) const {
    for (int k = 0; k < 3; ++k) residual[k] = (x[k] - surveyed[k]) * inv_sigma;
    return true;
  }
};

// What holds the world frame: surveyed control points, their positions
// unknowns weighted by the survey; or anchors, the given DLTs' own images of
// points where the moving markers are, their positions held.
enum class WorldFrame { kSurveyed, kAnchored };

// The observations an adjustment takes (for the held-out folds): the
// control points but those named in left_out_control, and the scene's
// reference points where moving_kept is empty or true.
struct Selection {
  std::set<std::string> left_out_control;
  std::vector<bool> moving_kept;
  bool Moving(size_t id) const { return moving_kept.empty() || moving_kept[id]; }
};

// One bundle adjustment: its unknowns and the problem over them.
class Adjustment {
 public:
  Adjustment(const SyncScene& scene, const std::vector<std::vector<ControlPointObservation>>& control, WorldFrame frame,
             const std::vector<Dlt>& dlts, const std::vector<ClockMapping>& maps, const SyncOptions& options,
             const Selection& selection, const PixelNoise& noise)
      : scene_(scene),
        dlts_(dlts),
        maps_(maps),
        inv_sigma_control_(1.0 / noise.control_px),
        inv_sigma_moving_(1.0 / noise.moving_px) {
    const int nc = scene.num_cameras;
    L_.resize(nc);
    D_.resize(nc);
    offset_.resize(nc);
    ppm_.resize(nc);
    for (int c = 0; c < nc; ++c) {
      std::copy(dlts[c].L.begin(), dlts[c].L.end(), L_[c].begin());
      for (int k = 0; k < 5; ++k) D_[c][k] = dlts[c].D[k] * kDistortionScale[k];
      offset_[c] = maps[c].offset_s;
      ppm_[c] = (maps[c].rate - 1.0) * 1e6;
    }
    AddControlPoints(control, frame, options, selection.left_out_control);
    AddMovingMarkers(maps, selection);
    HoldGauge(options);
  }

  int image_observations() const { return static_cast<int>(control_blocks_.size() + moving_blocks_.size()); }
  int control_points() const { return static_cast<int>(control_x_.size()); }

  // Only the points' positions are then solved for: their reprojection
  // errors at these DLTs and clocks (PointErrorsPx).
  void HoldCalibrationAndTiming() {
    for (size_t c = 0; c < L_.size(); ++c)
      for (double* block : {L_[c].data(), D_[c].data(), &offset_[c], &ppm_[c]})
        if (problem_.HasParameterBlock(block)) problem_.SetParameterBlockConstant(block);
    points_only_ = true;
  }

  bool Solve(std::string* why) {
    ceres::Solver::Options solver;
    // With the points alone unknown, there is nothing to eliminate them into.
    solver.linear_solver_type = points_only_ ? ceres::SPARSE_NORMAL_CHOLESKY : ceres::DENSE_SCHUR;
    // The rendered trials converge in about 30 iterations. On real
    // keypoints (OpenPose's, 10-20 px of noise and many outliers under the
    // robust loss) Gauss-Newton's steps shrink linearly, by about 0.8 an
    // iteration: the Pose2Sim trial's cameras 2 and 3 took some 110.
    solver.max_num_iterations = 200;
    // The points alone, each from its own images, are settled well within
    // the noise at Ceres' default tolerances; at these, the triangulations
    // of the held-out check went on for 100 iterations.
    if (!points_only_) {
      solver.function_tolerance = 1e-12;
      solver.parameter_tolerance = 1e-12;
    }
    // One thread: the threads of the Schur elimination add into the reduced
    // system in no fixed order, so that two runs differed in the last digits
    // (a line time at 1e-11 relative); and on problems this small one thread
    // was faster too (sync with free line times 0.84 s against 1.88 s).
    solver.num_threads = 1;
    solver.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem_, &summary);
    if (summary.termination_type == ceres::CONVERGENCE) return true;
    *why = "the refinement did not converge (" + summary.message + ")";
    return false;
  }

  // The moving markers' image noise the residuals show, px per coordinate:
  // their sum of squares over their degrees of freedom (less the points'
  // coordinates and the timing's unknowns).
  double MovingSigma() {
    ceres::Problem::EvaluateOptions eval;
    eval.residual_blocks = moving_blocks_;
    eval.apply_loss_function = false;
    std::vector<double> r;
    problem_.Evaluate(eval, nullptr, &r, nullptr, nullptr);
    double sum_sq = 0.0;
    for (double x : r) sum_sq += x * x;
    const double dof = static_cast<double>(r.size()) - 3.0 * moving_points_ - timing_parameters_;
    return dof > 0.0 ? std::sqrt(sum_sq / dof) / inv_sigma_moving_ : 0.0;
  }

  // The covariance of every camera's DLT coefficients at the solution,
  // kDltCoefficients a camera (L1..L11, then D1..D5; zero rows for the
  // terms held), the points' positions and the timing marginalised (Ceres'
  // Covariance over the whitened Jacobian), in the DLTs' own units. False
  // where it is rank deficient.
  bool DltCovariance(Eigen::MatrixXd* covariance) {
    std::vector<const double*> blocks;
    for (size_t c = 0; c < L_.size(); ++c) {
      blocks.push_back(L_[c].data());
      blocks.push_back(D_[c].data());
    }
    ceres::Covariance::Options options;
    options.algorithm_type = ceres::SPARSE_QR;
    options.num_threads = 1;
    ceres::Covariance estimate(options);
    if (!estimate.Compute(blocks, &problem_)) return false;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> joint(kDltCoefficients * L_.size(),
                                                                                 kDltCoefficients * L_.size());
    if (!estimate.GetCovarianceMatrix(blocks, joint.data())) return false;
    *covariance = joint;
    for (size_t c = 0; c < L_.size(); ++c)
      for (int k = 0; k < 5; ++k) {
        const Eigen::Index at = kDltCoefficients * static_cast<Eigen::Index>(c) + 11 + k;
        covariance->row(at) /= kDistortionScale[k];
        covariance->col(at) /= kDistortionScale[k];
      }
    return covariance->allFinite();
  }

  // Per reference point of the scene, the sum of its moving markers'
  // squared image residuals, px^2, weighted as in the fit (NaN for a point
  // not in the adjustment).
  std::vector<double> PointErrorsPx() {
    ceres::Problem::EvaluateOptions eval;
    eval.residual_blocks = moving_blocks_;
    eval.apply_loss_function = false;
    std::vector<double> r;
    problem_.Evaluate(eval, nullptr, &r, nullptr, nullptr);
    std::vector<double> out(scene_.points.size(), std::numeric_limits<double>::quiet_NaN());
    for (size_t b = 0; b < moving_block_point_.size(); ++b) {
      double& e = out[moving_block_point_[b]];
      if (std::isnan(e)) e = 0.0;
      e += (r[2 * b] * r[2 * b] + r[2 * b + 1] * r[2 * b + 1]) / (inv_sigma_moving_ * inv_sigma_moving_);
    }
    return out;
  }

  std::vector<ClockMapping> Maps() const {
    std::vector<ClockMapping> out = maps_;
    for (size_t c = 0; c < out.size(); ++c) {
      out[c].offset_s = offset_[c];
      out[c].rate = 1.0 + ppm_[c] * 1e-6;
    }
    return out;
  }

  std::vector<Dlt> Dlts() const {
    std::vector<Dlt> out = dlts_;
    for (size_t c = 0; c < out.size(); ++c) {
      std::copy(L_[c].begin(), L_[c].end(), out[c].L.begin());
      for (int k = 0; k < 5; ++k) out[c].D[k] = D_[c][k] / kDistortionScale[k];
    }
    return out;
  }

 private:
  void AddImageResidual(ceres::CostFunction* cost, std::vector<double*> blocks,
                        std::vector<ceres::ResidualBlockId>* group) {
    group->push_back(problem_.AddResidualBlock(cost, new ceres::SoftLOneLoss(kRobustWhitened), blocks));
  }

  void AddControlPoints(const std::vector<std::vector<ControlPointObservation>>& control, WorldFrame frame,
                        const SyncOptions& options, const std::set<std::string>& left_out) {
    const double inv_survey = 1.0 / options.survey_sigma;
    for (size_t c = 0; c < control.size(); ++c)
      for (const ControlPointObservation& o : control[c]) {
        if (left_out.count(o.name)) continue;
        auto [it, added] = control_x_.try_emplace(o.name, o.point_in_world);
        double* x = it->second.data();
        if (added && frame == WorldFrame::kSurveyed)
          problem_.AddResidualBlock(
              new ceres::AutoDiffCostFunction<SurveyCost, 3, 3>(new SurveyCost{o.point_in_world, inv_survey}), nullptr,
              x);
        AddImageResidual(new ceres::AutoDiffCostFunction<FixedObservationCost, 2, 11, 5, 3>(new FixedObservationCost{
                             o.uv_px.x(), o.uv_px.y(), dlts_[c].distortion_terms, &inv_sigma_control_}),
                         {L_[c].data(), D_[c].data(), x}, &control_blocks_);
        if (added && frame == WorldFrame::kAnchored) problem_.SetParameterBlockConstant(x);
      }
  }

  // Every reference point that another camera covers (CoverPoint).
  void AddMovingMarkers(const std::vector<ClockMapping>& maps, const Selection& selection) {
    const int ref = scene_.ref;
    moving_x_.resize(scene_.points.size());
    CoveringRuns others;
    for (size_t id = 0; id < scene_.points.size(); ++id) {
      if (!selection.Moving(id)) continue;
      const RefPoint& p = scene_.points[id];
      double u_ref, v_ref, weight;
      if (!scene_.splines[ref][p.marker]->Evaluate(p.t_ref, &u_ref, &v_ref, nullptr, nullptr, &weight) ||
          !CoverPoint(scene_, p, maps, &others, &moving_x_[id]))
        continue;
      double* x = moving_x_[id].data();
      ++moving_points_;
      AddImageResidual(new ceres::AutoDiffCostFunction<FixedObservationCost, 2, 11, 5, 3>(new FixedObservationCost{
                           u_ref, v_ref, dlts_[ref].distortion_terms, &inv_sigma_moving_, std::sqrt(weight)}),
                       {L_[ref].data(), D_[ref].data(), x}, &moving_blocks_);
      for (const auto& [c, run] : others)
        AddImageResidual(new ceres::AutoDiffCostFunction<TimedObservationCost, 2, 11, 5, 1, 1, 3>(
                             new TimedObservationCost{run, p.t_ref, dlts_[c].distortion_terms, &inv_sigma_moving_}),
                         {L_[c].data(), D_[c].data(), &offset_[c], &ppm_[c], x}, &moving_blocks_);
      moving_block_point_.resize(moving_blocks_.size(), id);
    }
  }

  // Unused distortion terms, the reference's clock and fixed rates held.
  void HoldGauge(const SyncOptions& options) {
    for (size_t c = 0; c < D_.size(); ++c) {
      if (!problem_.HasParameterBlock(D_[c].data())) continue;
      const int terms = dlts_[c].distortion_terms;
      if (terms == 0) {
        problem_.SetParameterBlockConstant(D_[c].data());
      } else if (terms < 5) {
        std::vector<int> held;
        for (int k = terms; k < 5; ++k) held.push_back(k);
        problem_.SetManifold(D_[c].data(), new ceres::SubsetManifold(5, held));
      }
    }
    for (size_t c = 0; c < offset_.size(); ++c) {
      if (!problem_.HasParameterBlock(&offset_[c])) continue;
      if (static_cast<int>(c) == scene_.ref) problem_.SetParameterBlockConstant(&offset_[c]);
      if (static_cast<int>(c) == scene_.ref || !options.free_rate) problem_.SetParameterBlockConstant(&ppm_[c]);
      timing_parameters_ += static_cast<int>(c) == scene_.ref ? 0 : options.free_rate ? 2 : 1;
    }
  }

  const SyncScene& scene_;
  const std::vector<Dlt>& dlts_;
  const std::vector<ClockMapping> maps_;
  double inv_sigma_control_, inv_sigma_moving_;
  ceres::Problem problem_;
  std::vector<std::array<double, 11>> L_;
  std::vector<std::array<double, 5>> D_;
  std::vector<double> offset_, ppm_;
  std::vector<Eigen::Vector3d> moving_x_;
  std::map<std::string, Eigen::Vector3d> control_x_;
  std::vector<ceres::ResidualBlockId> control_blocks_, moving_blocks_;
  std::vector<size_t> moving_block_point_;  // the reference point of each moving block
  bool points_only_ = false;
  int moving_points_ = 0;
  int timing_parameters_ = 0;  // offsets and rates solved for
};

std::vector<std::vector<ControlPointObservation>> OnlyNamed(
    const std::vector<std::vector<ControlPointObservation>>& control, const std::set<std::string>& names,
    bool keep_named) {
  std::vector<std::vector<ControlPointObservation>> out(control.size());
  for (size_t c = 0; c < control.size(); ++c)
    for (const ControlPointObservation& o : control[c])
      if (names.count(o.name) == static_cast<size_t>(keep_named)) out[c].push_back(o);
  return out;
}

// The held-out errors of the given and the refined DLTs over the same
// units, and their paired difference: d_j = (sum of e_refined^2 - sum of
// e_given^2) / n_j over unit j's n_j points (a control point, or a block of
// moving-marker points), its mean over its standard error (positive: the
// refinement worse). A held-out point is measured from its own images,
// whose error both share; pairing takes that out of the difference, which
// the two RMS alone would leave in.
struct HeldOutComparison {
  double given = 0.0, refined = 0.0;  // RMS over the points
  double change_sd = 0.0;             // mean d over its standard error
};

class PairedErrors {
 public:
  void Add(double given_sq, double refined_sq, int points) {
    sum_given_ += given_sq;
    sum_refined_ += refined_sq;
    points_ += points;
    differences_.push_back((refined_sq - given_sq) / points);
  }
  // False with fewer than 3 units.
  bool Compare(HeldOutComparison* out) const {
    const double n = differences_.size();
    if (n < 3) return false;
    out->given = std::sqrt(sum_given_ / points_);
    out->refined = std::sqrt(sum_refined_ / points_);
    double mean = 0.0, sum_sq = 0.0;
    for (double d : differences_) mean += d / n;
    for (double d : differences_) sum_sq += (d - mean) * (d - mean);
    const double standard_error = std::sqrt(sum_sq / (n - 1) / n);
    out->change_sd = standard_error > 0.0 ? mean / standard_error : 0.0;
    return true;
  }

 private:
  double sum_given_ = 0.0, sum_refined_ = 0.0;
  int points_ = 0;
  std::vector<double> differences_;
};

// Adds the points of `a` and `b` that both reconstructed, one unit each.
void AddPaired(const DltErrorReport& a, const DltErrorReport& b, PairedErrors* paired) {
  std::map<std::string, double> given(a.error_per_point.begin(), a.error_per_point.end());
  for (const auto& [name, e] : b.error_per_point) {
    const auto it = given.find(name);
    if (it != given.end()) paired->Add(it->second * it->second, e * e, 1);
  }
}

// The held-out comparison over kHeldOutFoldsBA folds of the control
// points: each fold reconstructed from DLTs made without it, linearly
// calibrated and refined. False when a fold leaves a camera too few points
// to calibrate, or fewer than 3 points were reconstructed.
bool HeldOutControlErrors(const SyncScene& scene, const std::vector<std::vector<ControlPointObservation>>& control,
                          const std::vector<Dlt>& dlts, const std::vector<Dlt>& refined,
                          const std::vector<ClockMapping>& maps, const SyncOptions& options, const PixelNoise& noise,
                          HeldOutComparison* out) {
  std::set<std::string> names;
  for (const auto& camera : control)
    for (const ControlPointObservation& o : camera) names.insert(o.name);
  PairedErrors paired;
  int index = 0;
  std::vector<std::set<std::string>> folds(kHeldOutFoldsBA);
  for (const std::string& name : names) folds[index++ % kHeldOutFoldsBA].insert(name);
  for (const std::set<std::string>& fold : folds) {
    const auto kept = OnlyNamed(control, fold, false), held = OnlyNamed(control, fold, true);
    std::vector<Dlt> linear_dlts = dlts;
    for (size_t c = 0; c < dlts.size(); ++c) {
      CalibrateOptions o;
      o.parameters = dlts[c].parameter_count();
      const DltCalibration k = CalibrateDlt(kept[c], o);
      if (!k.ok()) return false;
      linear_dlts[c] = k.dlt;
    }
    Adjustment adjustment(scene, control, WorldFrame::kSurveyed, refined, maps, options, {fold, {}}, noise);
    std::string why;
    if (!adjustment.Solve(&why)) return false;
    AddPaired(ComputeDltError(linear_dlts, held), ComputeDltError(adjustment.Dlts(), held), &paired);
  }
  return paired.Compare(out);
}

// Each reference point's moving markers reprojected, px^2 summed, weighted
// as in the fit (NaN where not covered): the points triangulated at these
// DLTs and clocks.
std::vector<double> ReprojectionErrorsPx(const SyncScene& scene, const std::vector<Dlt>& dlts,
                                         const std::vector<ClockMapping>& maps, const SyncOptions& options,
                                         const std::vector<bool>& points, const PixelNoise& noise) {
  Adjustment triangulation(scene, {}, WorldFrame::kAnchored, dlts, maps, options, {{}, points}, noise);
  triangulation.HoldCalibrationAndTiming();
  std::string why;
  if (!triangulation.Solve(&why)) return std::vector<double>(scene.points.size(), std::nan(""));
  return triangulation.PointErrorsPx();
}

// The held-out comparison where the anchors hold the frame: the moving
// markers' reference points in blocks of kHeldOutBlockS, alternately in
// kHeldOutFoldsBA folds; each fold's points triangulated and reprojected
// with the given DLTs at the clocks found, and with DLTs and clocks refined
// without them. A block is one unit: the splines' smoothing correlates
// neighbouring frames. False (with the reason) where a fold's refinement
// does not converge or fewer than 3 blocks were measured.
bool HeldOutMovingErrors(const SyncScene& scene, const std::vector<std::vector<ControlPointObservation>>& anchors,
                         const std::vector<Dlt>& dlts, const std::vector<ClockMapping>& maps,
                         const SyncOptions& options, const PixelNoise& noise, HeldOutComparison* out,
                         std::string* why) {
  const size_t n = scene.points.size();
  std::vector<int> block(n);
  for (size_t id = 0; id < n; ++id) block[id] = static_cast<int>(std::floor(scene.points[id].t_ref / kHeldOutBlockS));
  PairedErrors paired;
  for (int fold = 0; fold < kHeldOutFoldsBA; ++fold) {
    std::vector<bool> kept(n), held(n);
    for (size_t id = 0; id < n; ++id) {
      const int block_fold = (block[id] % kHeldOutFoldsBA + kHeldOutFoldsBA) % kHeldOutFoldsBA;
      held[id] = block_fold == fold;
      kept[id] = !held[id];
    }
    Adjustment adjustment(scene, anchors, WorldFrame::kAnchored, dlts, maps, options, {{}, kept}, noise);
    if (!adjustment.Solve(why)) {
      *why = "on half of the movement, held out in turn, " + *why;
      return false;
    }
    const std::vector<double> given = ReprojectionErrorsPx(scene, dlts, maps, options, held, noise);
    const std::vector<double> refined =
        ReprojectionErrorsPx(scene, adjustment.Dlts(), adjustment.Maps(), options, held, noise);
    std::map<int, std::array<double, 3>> sums;  // block: given, refined, points
    for (size_t id = 0; id < n; ++id)
      if (held[id] && std::isfinite(given[id]) && std::isfinite(refined[id])) {
        std::array<double, 3>& b = sums[block[id]];
        b[0] += given[id];
        b[1] += refined[id];
        b[2] += 1.0;
      }
    for (const auto& [b, sum] : sums) paired.Add(sum[0], sum[1], static_cast<int>(sum[2]));
  }
  if (paired.Compare(out)) return true;
  *why =
      "too little of the movement could be held out (fewer than 3 blocks of 0.25 s measured): the refinement "
      "cannot be checked";
  return false;
}

// The anchors of the given DLTs: up to kAnchorPoints of the moving markers'
// reference points, evenly through the scene, triangulated at the clocks
// found, and each camera's image of them through its given DLT.
std::vector<std::vector<ControlPointObservation>> GivenDltAnchors(const SyncScene& scene, const std::vector<Dlt>& dlts,
                                                                  const std::vector<ClockMapping>& maps) {
  std::vector<std::vector<ControlPointObservation>> anchors(dlts.size());
  const size_t step = std::max<size_t>(1, scene.points.size() / kAnchorPoints);
  CoveringRuns others;
  for (size_t id = 0; id < scene.points.size(); id += step) {
    Eigen::Vector3d x;
    if (!CoverPoint(scene, scene.points[id], maps, &others, &x)) continue;
    for (size_t c = 0; c < dlts.size(); ++c)
      anchors[c].push_back({"anchor " + std::to_string(id), x, dlts[c].Project(x)});
  }
  return anchors;
}

// The scene of the search at the mappings found.
bool SceneAt(const CameraSource& source, const std::vector<Dlt>& dlts, const std::vector<ClockMapping>& maps,
             const SyncOptions& options, SyncLoader* loader, SyncScene* scene, std::string* error) {
  const std::vector<TimeInterval> windows = SyncWindows(source.Extent(options.reference), options);
  int static_markers = 0;
  if (!BuildSearchScene(source, dlts, options, windows, loader, scene, &static_markers, error)) return false;
  if (scene->points.empty()) {
    *error = "no moving marker to refine the calibration with";
    return false;
  }
  return AttachAtMappings(source, maps, windows, options, loader, scene, error);
}

// The held-out check of `refined`: over the control points, or where none
// were given, over the moving markers. False (with the reason) to refuse.
bool HeldOutCheck(const SyncScene& scene, const std::vector<std::vector<ControlPointObservation>>& control,
                  WorldFrame frame, const std::vector<Dlt>& dlts, const std::vector<Dlt>& refined,
                  const std::vector<ClockMapping>& maps, const SyncOptions& options, const PixelNoise& noise,
                  CalibrationRefinementReport* report) {
  HeldOutComparison held_out;
  if (frame == WorldFrame::kSurveyed &&
      !HeldOutControlErrors(scene, control, dlts, refined, maps, options, noise, &held_out)) {
    report->reason = "too few control points to hold half of them out: the refinement cannot be checked";
    return false;
  }
  if (frame == WorldFrame::kAnchored &&
      !HeldOutMovingErrors(scene, control, dlts, maps, options, noise, &held_out, &report->reason))
    return false;
  report->held_out_before = held_out.given;
  report->held_out_after = held_out.refined;
  report->held_out_change_sd = held_out.change_sd;
  if (held_out.change_sd <= kMaxHeldOutWorseningSd) return true;
  report->reason = frame == WorldFrame::kSurveyed ? "the refinement raises the held-out DLT error beyond its noise"
                                                  : "the refinement raises the held-out moving markers' reprojection "
                                                    "error beyond its noise";
  return false;
}

}  // namespace

CalibrationRefinement RefineCalibration(const CameraSource& source, const std::vector<Dlt>& dlts,
                                        const std::vector<std::vector<ControlPointObservation>>& given_control,
                                        const SyncResult& found, const SyncOptions& options) {
  DLTSYNC_CHECK(found.ok && !found.ambiguous) << "the refinement starts from an unambiguous answer";
  DLTSYNC_CHECK(given_control.empty() || given_control.size() == dlts.size())
      << given_control.size() << " control sets for " << dlts.size() << " DLTs";
  const bool surveyed =
      std::any_of(given_control.begin(), given_control.end(), [](const auto& c) { return !c.empty(); });
  const WorldFrame frame = surveyed ? WorldFrame::kSurveyed : WorldFrame::kAnchored;
  CalibrationRefinement out;
  out.dlts = dlts;
  CalibrationRefinementReport& report = out.report;
  report.tried = true;
  report.survey_sigma = surveyed ? options.survey_sigma : 0.0;
  report.prior_sigma_px = surveyed ? 0.0 : options.dlt_prior_px;
  std::vector<ClockMapping> maps(found.cameras.begin(), found.cameras.end());
  const RollingShutterCameras instants(source, maps);
  SyncLoader loader(instants, options);
  SyncScene scene;
  if (!SceneAt(instants, dlts, maps, options, &loader, &scene, &report.reason)) return out;
  const std::vector<std::vector<ControlPointObservation>> control =
      surveyed ? given_control : GivenDltAnchors(scene, dlts, maps);
  if (surveyed) report.dlt_error_before = report.dlt_error_after = ComputeDltError(dlts, control).rms_error;
  // The control points' noise of the given calibration, over every camera
  // (or the prior's), and the moving markers' detection noise.
  PixelNoise noise;
  double sum_sq = 0.0;
  for (size_t c = 0; c < dlts.size(); ++c) sum_sq += std::pow(ControlPointNoisePx(dlts[c], control[c]), 2);
  noise.control_px = surveyed ? std::max(kMinPixelSigma, std::sqrt(sum_sq / dlts.size())) : options.dlt_prior_px;
  noise.moving_px = std::max(kMinPixelSigma, DetectionNoisePx(scene));
  Adjustment adjustment(scene, control, frame, dlts, maps, options, {}, noise);
  if (!adjustment.Solve(&report.reason)) return out;
  const std::vector<Dlt> refined = adjustment.Dlts();
  report.pixel_sigma_px = adjustment.MovingSigma();
  report.control_sigma_px = surveyed ? noise.control_px : 0.0;
  report.detection_sigma_px = noise.moving_px;
  report.control_points = surveyed ? adjustment.control_points() : 0;
  report.image_observations = adjustment.image_observations();
  if (surveyed) report.dlt_error_after = ComputeDltError(refined, control).rms_error;
  if (!HeldOutCheck(scene, control, frame, dlts, refined, maps, options, noise, &report)) return out;
  if (!adjustment.DltCovariance(&out.covariance)) {
    report.reason = "the refined DLTs' covariance cannot be computed (too few observations pin them down)";
    return out;
  }
  report.used = true;
  out.dlts = refined;
  return out;
}

}  // namespace dltsync
