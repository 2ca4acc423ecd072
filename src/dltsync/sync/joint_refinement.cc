#include "dltsync/sync/joint_refinement.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>

#include "dltsync/core/check.h"

namespace dltsync {
namespace {

inline double ScalarPart(double x) { return x; }
template <typename T, int N>
double ScalarPart(const ceres::Jet<T, N>& x) {
  return x.a;
}

template <typename T>
void PlaneResiduals(const Dlt& dlt, const T& observed_u, const T& observed_v, const T* x, T* residual) {
  T u, v;
  dlt.Undistort(observed_u, observed_v, &u, &v);
  const auto& L = dlt.L;
  const T a[2][3] = {{L[0] - L[8] * u, L[1] - L[9] * u, L[2] - L[10] * u},
                     {L[4] - L[8] * v, L[5] - L[9] * v, L[6] - L[10] * v}};
  const T d[2] = {u - L[3], v - L[7]};
  for (int r = 0; r < 2; ++r) {
    const T norm = ceres::sqrt(a[r][0] * a[r][0] + a[r][1] * a[r][1] + a[r][2] * a[r][2]);
    residual[r] = (a[r][0] * x[0] + a[r][1] * x[1] + a[r][2] * x[2] - d[r]) / norm;
  }
}

// The reference camera's two planes at a point: they do not move. Each
// residual is times sqrt(weight), as every cost here (objective.h).
struct FixedPlanesCost {
  PlanePair planes;
  template <typename T>
  bool operator()(const T* x, T* residual) const {
    const double scale = std::sqrt(planes.weight);
    for (int r = 0; r < 2; ++r)
      residual[r] = scale * (planes.normals(r, 0) * x[0] + planes.normals(r, 1) * x[1] + planes.normals(r, 2) * x[2] -
                             planes.offsets(r));
    return true;
  }
};

// A camera's planes at a point, through its spline at the instant
// t = (t_ref - offset) / (1 + ppm 1e-6). The spline's samples sit at the
// instants of the scene's line time l; at l + delta the observation seen at t
// is the spline's at s = t - delta v(s), taken to first order as
// s = t - delta v(t) (the refinement is repeated from splines at the new
// line time until delta is negligible). The spline is linearised at the
// current s, which gives Ceres the exact value and first derivative.
// Points are chosen with a frame of margin inside their runs; a trial step
// that still leaves a run is evaluated on the run's end tangent (a local
// model for the solver only: the final offsets are re-checked by the slices).
struct SplinePlanesCost {
  const TrackSpline::Run* run;
  const Dlt* dlt;
  double t_ref;
  template <typename T>
  bool operator()(const T* offset, const T* ppm, const T* delta, const T* x, T* residual) const {
    const T instant = (T(t_ref) - offset[0]) / (T(1.0) + ppm[0] * 1e-6);
    const double v_at_instant = run->v.Evaluate(std::clamp(ScalarPart(instant), run->u.t_begin(), run->u.t_end()));
    const T t = instant - delta[0] * v_at_instant;
    const double t0 = std::clamp(ScalarPart(t), run->u.t_begin(), run->u.t_end());
    double u0, du, v0, dv;
    run->u.EvaluateWithSlope(t0, &u0, &du);
    run->v.EvaluateWithSlope(t0, &v0, &dv);
    const T u = T(u0) + du * (t - t0), v = T(v0) + dv * (t - t0);
    PlaneResiduals(*dlt, u, v, x, residual);
    const double scale = std::sqrt(run->WeightAt(t0));
    residual[0] *= scale;
    residual[1] *= scale;
    return true;
  }
};

}  // namespace

// All offsets (and rates) at once, with the 3D points as nuisance parameters
// that the Schur complement eliminates.
bool RefineJointly(const SyncScene& scene, const SyncOptions& options, std::vector<ClockMapping>* maps,
                   std::string* message, const std::vector<int>* multiplicity) {
  const int nc = scene.num_cameras;
  DLTSYNC_CHECK(static_cast<int>(maps->size()) == nc) << maps->size() << " mappings for " << nc << " cameras";
  DLTSYNC_CHECK(!multiplicity || multiplicity->size() == scene.points.size()) << "one multiplicity per point";
  std::vector<double> offset(nc), ppm(nc), delta(nc);
  for (int c = 0; c < nc; ++c) {
    offset[c] = (*maps)[c].offset_s;
    ppm[c] = ((*maps)[c].rate - 1.0) * 1e6;
    delta[c] = (*maps)[c].line_time_s - scene.LineTime(c);
  }
  const int ref = scene.ref;
  const bool ref_line_time_free = options.LineTimeFree(ref);
  ceres::Problem problem;
  std::vector<Eigen::Vector3d> points(scene.points.size());
  CoveringRuns others;
  int used = 0;
  for (size_t id = 0; id < scene.points.size(); ++id) {
    const RefPoint& p = scene.points[id];
    const int times = multiplicity ? (*multiplicity)[id] : 1;
    if (times == 0 || !CoverPoint(scene, p, *maps, &others, &points[id])) continue;
    // Counted `times` times: the cost scaled (Ceres owns each loss).
    const auto counted = [times]() -> ceres::LossFunction* {
      return times == 1 ? nullptr : new ceres::ScaledLoss(nullptr, times, ceres::TAKE_OWNERSHIP);
    };
    const auto add_spline_cost = [&](int c, const TrackSpline::Run* run) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SplinePlanesCost, 2, 1, 1, 1, 3>(
                                   new SplinePlanesCost{run, &(*scene.dlts)[c], p.t_ref}),
                               counted(), &offset[c], &ppm[c], &delta[c], points[id].data());
    };
    // The reference's planes move only with its line time.
    const TrackSpline::Run* ref_run = ref_line_time_free ? scene.RunCovering(ref, p.marker, p.t_ref, p.t_ref) : nullptr;
    if (ref_run != nullptr)
      add_spline_cost(ref, ref_run);
    else
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<FixedPlanesCost, 2, 3>(new FixedPlanesCost{p.ref_planes}), counted(),
          points[id].data());
    for (const auto& [c, run] : others) add_spline_cost(c, run);
    ++used;
  }
  if (used == 0) {
    *message = "no marker is seen by the reference and another camera at once";
    return false;
  }
  for (int c = 0; c < nc; ++c) {
    if (!problem.HasParameterBlock(&offset[c])) continue;
    if (!options.free_rate || c == ref) problem.SetParameterBlockConstant(&ppm[c]);
    if (c == ref) problem.SetParameterBlockConstant(&offset[c]);
    if (!options.LineTimeFree(c)) {
      problem.SetParameterBlockConstant(&delta[c]);
      continue;
    }
    // Within the readouts a frame allows, whatever the motion can tell.
    const double longest = kLineTimeLimitFraction * LongestLineTime(scene, c);
    delta[c] = std::clamp(delta[c], -longest - scene.LineTime(c), longest - scene.LineTime(c));
    problem.SetParameterLowerBound(&delta[c], 0, -longest - scene.LineTime(c));
    problem.SetParameterUpperBound(&delta[c], 0, longest - scene.LineTime(c));
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_SCHUR;
  solver.max_num_iterations = 50;
  solver.function_tolerance = 1e-12;
  solver.gradient_tolerance = 1e-14;
  solver.parameter_tolerance = 1e-12;
  // One thread: the threads of the Schur elimination add into the reduced
  // system in no fixed order, so that two runs differed in the last digits
  // (a line time at 1e-11 relative); and on problems this small one thread
  // was faster too (sync with free line times 0.84 s against 1.88 s).
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    *message = "the joint refinement failed: " + summary.message;
    return false;
  }
  for (int c = 0; c < nc; ++c) {
    if (problem.HasParameterBlock(&delta[c])) (*maps)[c].line_time_s = scene.LineTime(c) + delta[c];
    if (c == ref) continue;
    (*maps)[c].offset_s = offset[c];
    (*maps)[c].rate = 1.0 + ppm[c] * 1e-6;
  }
  return true;
}

}  // namespace dltsync
