#include "dltsync/sync/offset_search.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "dltsync/dlt/reconstruct.h"
#include "dltsync/sync/genlock.h"
#include "dltsync/sync/hyperbola.h"

namespace dltsync {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kSliceGridPoints = 11;
constexpr int kMaxBootstrapBlocks = 40;
constexpr int kMinBlockFrames = 5;
constexpr int kMaxCandidates = 6;

// One marker at one reference frame: the unit of the objective.
struct RefPoint {
  int marker = 0;
  double t_ref = 0.0;
  PlanePair ref_planes;  // from the reference camera's spline at t_ref
};

// One camera's moving-marker splines, as fitted from the part of its
// recording that a stage read.
struct FittedCamera {
  std::vector<std::string> markers;  // per track
  std::vector<TrackSpline> splines;  // per track; empty for markers that stand still
};

struct Scene {
  const std::vector<Dlt>* dlts = nullptr;
  int ref = 0;
  int num_cameras = 0;
  std::vector<std::string> markers;
  std::map<std::string, int> marker_index;
  std::vector<std::vector<const TrackSpline*>> splines;       // [camera][marker], may be null
  std::vector<std::shared_ptr<const FittedCamera>> attached;  // [camera]: what splines points into
  std::vector<RefPoint> points;                               // in time order
  std::vector<double> frame_period_s;

  bool Planes(int cam, int marker, double t_cam, PlanePair* out) const {
    const TrackSpline* s = splines[cam][marker];
    double u, v;
    if (s == nullptr || !s->Evaluate(t_cam, &u, &v)) return false;
    *out = ObservationPlanes((*dlts)[cam], u, v);
    return true;
  }
  // The run of camera cam's spline covering the whole interval, or nullptr.
  const TrackSpline::Run* RunCovering(int cam, int marker, double t0, double t1) const {
    const TrackSpline* s = splines[cam][marker];
    if (s == nullptr) return nullptr;
    const TrackSpline::Run* a = s->RunAt(std::min(t0, t1));
    return (a != nullptr && a == s->RunAt(std::max(t0, t1))) ? a : nullptr;
  }
};

double PointR2(std::span<const PlanePair> planes) {
  Eigen::Vector3d x;
  double sum_sq;
  if (!SolvePlanes(planes, &x, &sum_sq)) return kNaN;
  return sum_sq / (2.0 * planes.size());
}

// R^2 of the reference paired with camera `cam` alone at offset o (rate 1),
// over the points where camera `cam` has data. *count: points used.
double PairR2(const Scene& scene, const std::vector<int>& point_ids, int cam, double offset_s, int* count) {
  double sum = 0.0;
  int n = 0;
  PlanePair planes[2];
  for (int id : point_ids) {
    const RefPoint& p = scene.points[id];
    planes[0] = p.ref_planes;
    if (!scene.Planes(cam, p.marker, p.t_ref - offset_s, &planes[1])) continue;
    const double r2 = PointR2(planes);
    if (std::isnan(r2)) continue;
    sum += r2;
    ++n;
  }
  *count = n;
  return n > 0 ? sum / n : kNaN;
}

// R^2 against the offset of one camera with every other camera held at its
// mapping, on a fixed set of points (those the varying camera covers over the
// whole window), tabulated per point so that the bootstrap can resample.
struct Slice {
  int cam = 0;
  std::vector<double> grid_s;                            // offsets of the varying camera
  std::vector<int> point_ids;                            // points used
  std::vector<std::array<double, kSliceGridPoints>> r2;  // per point, per grid offset
  std::vector<double> mean_r2;                           // per grid offset
  HyperbolaFit fit;
  double relative_rise = 0.0;  // (R^2 at the edges - R^2 at the centre) / centre
  std::string note;            // set when the offset is not pinned down
};

Slice TabulateSlice(const Scene& scene, const std::vector<ClockMapping>& maps, const std::vector<int>& cams, int var,
                    double centre_s, double half_width_s, const std::vector<int>& point_ids) {
  Slice slice;
  slice.cam = var;
  for (int g = 0; g < kSliceGridPoints; ++g)
    slice.grid_s.push_back(centre_s + half_width_s * (2.0 * g / (kSliceGridPoints - 1) - 1.0));
  const ClockMapping& m = maps[var];
  std::vector<PlanePair> planes;
  for (int id : point_ids) {
    const RefPoint& p = scene.points[id];
    const double t_lo = (p.t_ref - slice.grid_s.back()) / m.rate, t_hi = (p.t_ref - slice.grid_s.front()) / m.rate;
    if (scene.RunCovering(var, p.marker, t_lo, t_hi) == nullptr) continue;
    planes.clear();
    planes.push_back(p.ref_planes);
    for (int c : cams) {
      if (c == var || c == scene.ref) continue;
      PlanePair pp;
      if (scene.Planes(c, p.marker, maps[c].ToCamera(p.t_ref), &pp)) planes.push_back(pp);
    }
    planes.emplace_back();
    std::array<double, kSliceGridPoints> row;
    bool ok = true;
    for (int g = 0; g < kSliceGridPoints && ok; ++g) {
      scene.Planes(var, p.marker, (p.t_ref - slice.grid_s[g]) / m.rate, &planes.back());
      row[g] = PointR2(planes);
      ok = !std::isnan(row[g]);
    }
    if (!ok) continue;
    slice.point_ids.push_back(id);
    slice.r2.push_back(row);
  }
  slice.mean_r2.assign(kSliceGridPoints, kNaN);
  if (slice.point_ids.empty()) return slice;
  for (int g = 0; g < kSliceGridPoints; ++g) {
    double s = 0.0;
    for (const auto& row : slice.r2) s += row[g];
    slice.mean_r2[g] = s / slice.r2.size();
  }
  const double centre = slice.mean_r2[kSliceGridPoints / 2];
  const double edges = 0.5 * (slice.mean_r2.front() + slice.mean_r2.back());
  slice.relative_rise = centre > 0.0 ? (edges - centre) / centre : (edges > 0.0 ? 1e30 : 0.0);
  slice.fit = FitHyperbola(slice.grid_s, slice.mean_r2);
  return slice;
}

// The hyperbola around a minimum near centre_s, on the given points. The
// window starts at one frame each side and doubles until R at its edges is
// at least twice R at the centre (R^2 rises kMinRise-fold). Then, from that
// fit, it is set where R^2 rises about kTargetRise-fold (narrower for fast
// motion, which keeps the curve in the hyperbola's linear regime) and
// re-centred on the vertex, twice at most.
constexpr double kMinRise = 3.0;
constexpr double kTargetRise = 10.0;

Slice FitSlice(const Scene& scene, const std::vector<ClockMapping>& maps, const std::vector<int>& cams, int var,
               double centre_s, const SyncOptions& options, const std::vector<int>& point_ids) {
  const double period = scene.frame_period_s[var];
  double w = period;
  Slice slice = TabulateSlice(scene, maps, cams, var, centre_s, w, point_ids);
  while (!slice.point_ids.empty() && slice.relative_rise < kMinRise && w < options.max_window_frames * period) {
    w *= 2.0;
    slice = TabulateSlice(scene, maps, cams, var, centre_s, w, point_ids);
  }
  for (int pass = 0; pass < 2 && slice.fit.ok && slice.relative_rise >= kMinRise; ++pass) {
    const double w_target =
        std::clamp(slice.fit.k > 0.0 ? std::sqrt(kTargetRise) * slice.fit.sigma / slice.fit.k : 0.0, period / 16, w);
    const double c = std::clamp(slice.fit.t0_s, centre_s - w, centre_s + w);
    if (w_target > 0.7 * w && std::abs(c - centre_s) < 0.25 * w) break;
    centre_s = c;
    w = w_target;
    slice = TabulateSlice(scene, maps, cams, var, centre_s, w, point_ids);
  }
  std::ostringstream note;
  const double min_rise_r2 = (1.0 + options.min_relative_rise) * (1.0 + options.min_relative_rise) - 1.0;
  if (slice.point_ids.empty()) {
    note << "no marker is seen by this camera and the reference around the best offset";
  } else if (slice.relative_rise < min_rise_r2 || !slice.fit.ok) {
    note << "the motion does not pin the offset down: R changes by less than " << 100 * options.min_relative_rise
         << "% over +/-" << w * 1e3 << " ms";
  } else if (std::abs(slice.fit.t0_s - slice.grid_s[kSliceGridPoints / 2]) > w) {
    note << "the residual curve has no clear minimum near " << centre_s << " s";
  }
  slice.note = note.str();
  return slice;
}

// 95% interval of the slice's vertex by a two-way bootstrap: blocks of
// reference frames (keeping the correlation between nearby frames and between
// the markers of one frame) crossed with markers (keeping each marker's own
// systematic error, such as a keypoint that means different things in
// different views), both drawn with replacement. Returns false when too many
// replicates have no minimum inside the window.
bool BootstrapInterval(const Scene& scene, const Slice& slice, const SyncOptions& options, double ci[2]) {
  if (options.bootstrap_replicates == 0) {
    ci[0] = ci[1] = slice.fit.t0_s;
    return true;
  }
  const int n = static_cast<int>(slice.point_ids.size());
  const double t_first = scene.points[slice.point_ids.front()].t_ref;
  const double t_last = scene.points[slice.point_ids.back()].t_ref;
  std::set<double> frames;
  std::map<int, int> marker_slot;
  for (int id : slice.point_ids) {
    frames.insert(scene.points[id].t_ref);
    marker_slot.emplace(scene.points[id].marker, 0);
  }
  int slot = 0;
  for (auto& [marker, index] : marker_slot) index = slot++;
  const int num_markers = slot;
  const int num_blocks = std::clamp<int>(static_cast<int>(frames.size()) / kMinBlockFrames, 1, kMaxBootstrapBlocks);
  const double block_s = (t_last - t_first) / num_blocks;
  using Row = std::array<double, kSliceGridPoints>;
  std::vector<Row> cell_sum(static_cast<size_t>(num_blocks) * num_markers);
  std::vector<int> cell_count(cell_sum.size(), 0);
  for (auto& row : cell_sum) row.fill(0.0);
  for (int i = 0; i < n; ++i) {
    const RefPoint& p = scene.points[slice.point_ids[i]];
    const int b = block_s > 0.0 ? std::min(num_blocks - 1, static_cast<int>((p.t_ref - t_first) / block_s)) : 0;
    const size_t cell = static_cast<size_t>(b) * num_markers + marker_slot[p.marker];
    for (int g = 0; g < kSliceGridPoints; ++g) cell_sum[cell][g] += slice.r2[i][g];
    ++cell_count[cell];
  }
  std::mt19937 rng(options.seed + 7919u * static_cast<unsigned>(slice.cam));
  std::uniform_int_distribution<int> pick_block(0, num_blocks - 1), pick_marker(0, num_markers - 1);
  std::vector<double> t0;
  int failures = 0;
  std::vector<double> r2(kSliceGridPoints);
  std::vector<int> block_weight(num_blocks), marker_weight(num_markers);
  const double lo = slice.grid_s.front(), hi = slice.grid_s.back();
  for (int rep = 0; rep < options.bootstrap_replicates; ++rep) {
    std::fill(block_weight.begin(), block_weight.end(), 0);
    std::fill(marker_weight.begin(), marker_weight.end(), 0);
    for (int k = 0; k < num_blocks; ++k) ++block_weight[pick_block(rng)];
    for (int k = 0; k < num_markers; ++k) ++marker_weight[pick_marker(rng)];
    std::fill(r2.begin(), r2.end(), 0.0);
    long count = 0;
    for (int b = 0; b < num_blocks; ++b) {
      if (block_weight[b] == 0) continue;
      for (int m = 0; m < num_markers; ++m) {
        const int w = block_weight[b] * marker_weight[m];
        const size_t cell = static_cast<size_t>(b) * num_markers + m;
        if (w == 0 || cell_count[cell] == 0) continue;
        for (int g = 0; g < kSliceGridPoints; ++g) r2[g] += w * cell_sum[cell][g];
        count += static_cast<long>(w) * cell_count[cell];
      }
    }
    const HyperbolaFit fit = count > 0 ? FitHyperbola(slice.grid_s, r2) : HyperbolaFit{};
    if (!fit.ok || fit.t0_s < lo || fit.t0_s > hi) {
      ++failures;
      continue;
    }
    t0.push_back(fit.t0_s);
  }
  // Failed replicates have their vertex outside the window (or none): count
  // them at the window's edges, which widens the interval honestly.
  for (int f = 0; f < failures; ++f) t0.push_back(f % 2 ? lo : hi);
  std::sort(t0.begin(), t0.end());
  const auto quantile = [&](double q) {
    return t0[std::min<size_t>(t0.size() - 1, static_cast<size_t>(q * t0.size()))];
  };
  ci[0] = quantile(0.025);
  ci[1] = quantile(0.975);
  return failures <= 0.025 * options.bootstrap_replicates;
}

// --- joint refinement ---------------------------------------------------------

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

// The reference camera's two planes at a point: they do not move.
struct FixedPlanesCost {
  PlanePair planes;
  template <typename T>
  bool operator()(const T* x, T* residual) const {
    for (int r = 0; r < 2; ++r)
      residual[r] =
          planes.normals(r, 0) * x[0] + planes.normals(r, 1) * x[1] + planes.normals(r, 2) * x[2] - planes.offsets(r);
    return true;
  }
};

// Another camera's planes at a point, through its spline at
// t_cam = (t_ref - offset) / (1 + ppm 1e-6). The spline is linearised at the
// current t_cam, which gives Ceres the exact value and first derivative.
// Points are chosen with a frame of margin inside their runs; a trial step
// that still leaves a run is evaluated on the run's end tangent (a local
// model for the solver only: the final offsets are re-checked by the slices).
struct SplinePlanesCost {
  const TrackSpline::Run* run;
  const Dlt* dlt;
  double t_ref;
  template <typename T>
  bool operator()(const T* offset, const T* ppm, const T* x, T* residual) const {
    const T t = (T(t_ref) - offset[0]) / (T(1.0) + ppm[0] * 1e-6);
    const double t0 = std::clamp(ScalarPart(t), run->u.t_begin(), run->u.t_end());
    double u0, du, v0, dv;
    run->u.EvaluateWithSlope(t0, &u0, &du);
    run->v.EvaluateWithSlope(t0, &v0, &dv);
    const T u = T(u0) + du * (t - t0), v = T(v0) + dv * (t - t0);
    PlaneResiduals(*dlt, u, v, x, residual);
    return true;
  }
};

// All offsets (and rates) at once, with the 3D points as nuisance parameters
// that the Schur complement eliminates.
bool RefineJointly(const Scene& scene, const SyncOptions& options, std::vector<ClockMapping>* maps,
                   std::string* message) {
  const int nc = scene.num_cameras;
  std::vector<double> offset(nc), ppm(nc);
  for (int c = 0; c < nc; ++c) {
    offset[c] = (*maps)[c].offset_s;
    ppm[c] = ((*maps)[c].rate - 1.0) * 1e6;
  }
  ceres::Problem problem;
  std::vector<Eigen::Vector3d> points(scene.points.size());
  std::vector<PlanePair> planes;
  int used = 0;
  for (size_t id = 0; id < scene.points.size(); ++id) {
    const RefPoint& p = scene.points[id];
    planes.assign(1, p.ref_planes);
    std::vector<std::pair<int, const TrackSpline::Run*>> others;
    for (int c = 0; c < nc; ++c) {
      if (c == scene.ref || scene.splines[c][p.marker] == nullptr) continue;
      const double t = (*maps)[c].ToCamera(p.t_ref);
      // Keep a margin so that the steps of the solver stay inside the run.
      const double margin = scene.frame_period_s[c];
      const TrackSpline::Run* run = scene.RunCovering(c, p.marker, t - margin, t + margin);
      PlanePair pp;
      if (run == nullptr || !scene.Planes(c, p.marker, t, &pp)) continue;
      planes.push_back(pp);
      others.emplace_back(c, run);
    }
    double sum_sq;
    if (others.empty() || !SolvePlanes(planes, &points[id], &sum_sq)) continue;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<FixedPlanesCost, 2, 3>(new FixedPlanesCost{p.ref_planes}),
                             nullptr, points[id].data());
    for (const auto& [c, run] : others)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SplinePlanesCost, 2, 1, 1, 3>(
                                   new SplinePlanesCost{run, &(*scene.dlts)[c], p.t_ref}),
                               nullptr, &offset[c], &ppm[c], points[id].data());
    ++used;
  }
  if (used == 0) {
    *message = "no marker is seen by the reference and another camera at once";
    return false;
  }
  for (int c = 0; c < nc; ++c) {
    if (!problem.HasParameterBlock(&offset[c])) continue;
    if (!options.free_rate) problem.SetParameterBlockConstant(&ppm[c]);
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_SCHUR;
  solver.max_num_iterations = 50;
  solver.function_tolerance = 1e-12;
  solver.gradient_tolerance = 1e-14;
  solver.parameter_tolerance = 1e-12;
  solver.num_threads = 2;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    *message = "the joint refinement failed: " + summary.message;
    return false;
  }
  for (int c = 0; c < nc; ++c) {
    if (c == scene.ref) continue;
    (*maps)[c].offset_s = offset[c];
    (*maps)[c].rate = 1.0 + ppm[c] * 1e-6;
  }
  return true;
}

// How far a marker travels in the image: the larger of the 5-95% ranges of
// its u and v, px. Robust to a few outlying detections.
double ImageMotionPx(const Track& track) {
  if (track.samples.size() < 2) return 0.0;
  std::vector<double> u, v;
  for (const TrackSample& s : track.samples) u.push_back(s.u_px), v.push_back(s.v_px);
  const auto range = [](std::vector<double>& x) {
    std::sort(x.begin(), x.end());
    const size_t lo = x.size() / 20, hi = x.size() - 1 - x.size() / 20;
    return x[hi] - x[lo];
  };
  return std::max(range(u), range(v));
}

}  // namespace

bool SyncOptions::IsValid(std::string* error) const {
  std::ostringstream os;
  if (!(max_offset_s > 0.0))
    os << "max_offset_s must be > 0";
  else if (!(min_overlap_fraction > 0.0 && min_overlap_fraction <= 1.0))
    os << "min_overlap_fraction must be in (0, 1]";
  else if (!(tolerance_s >= 0.0 && std::isfinite(tolerance_s)))
    os << "tolerance_s must be a finite number >= 0";
  else if (!(ambiguity_ratio >= 1.0))
    os << "ambiguity_ratio must be >= 1";
  else if (bootstrap_replicates < 0)
    os << "bootstrap_replicates must be >= 0";
  else if (!(sync_span_s > 0.0) || sync_windows < 1)
    os << "sync_span_s must be > 0 and sync_windows >= 1";
  else if (coarse_max_frames < 3)
    os << "coarse_max_frames must be >= 3";
  else if (max_window_frames < 1)
    os << "max_window_frames must be >= 1";
  else if (!splines.spline.IsValid(error))
    return false;
  if (os.str().empty()) return true;
  *error = os.str();
  return false;
}

namespace {

std::set<std::string> MovingMarkersOf(const std::vector<const CameraData*>& cameras, double min_motion_px) {
  std::set<std::string> moving;
  for (const CameraData* cam : cameras)
    for (const Track& t : cam->tracks)
      if (ImageMotionPx(t) >= min_motion_px) moving.insert(t.marker);
  return moving;
}

}  // namespace

std::set<std::string> MovingMarkers(const std::vector<CameraData>& cameras, double min_motion_px) {
  std::vector<const CameraData*> pointers;
  for (const CameraData& c : cameras) pointers.push_back(&c);
  return MovingMarkersOf(pointers, min_motion_px);
}

std::vector<TrackSpline> FitTrackSplines(const CameraData& camera, const TrackSplineOptions& options,
                                         const std::set<std::string>* only) {
  std::vector<TrackSpline> splines(camera.tracks.size());
  std::vector<size_t> jobs;
  for (size_t k = 0; k < camera.tracks.size(); ++k)
    if (!only || only->count(camera.tracks[k].marker)) jobs.push_back(k);
  // Tracks are independent: share them out over the cores.
  std::atomic<size_t> next{0};
  const auto work = [&] {
    for (size_t j = next++; j < jobs.size(); j = next++)
      splines[jobs[j]] = TrackSpline::Fit(camera.tracks[jobs[j]], options);
  };
  const unsigned threads = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (unsigned i = 1; i < threads && i < jobs.size(); ++i) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  return splines;
}

std::vector<TimeInterval> SyncWindows(const CameraData& reference, const SyncOptions& options) {
  const double first = reference.first_time_s, last = reference.last_time_s, length = last - first;
  if (length <= options.sync_span_s) return {{first, last}};
  std::vector<TimeInterval> windows;
  const double half = 0.5 * options.sync_span_s / options.sync_windows;
  for (int i = 0; i < options.sync_windows; ++i) {
    const double centre = first + (i + 0.5) * length / options.sync_windows;
    windows.push_back({centre - half, centre + half});
  }
  return windows;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Samples read beyond each end of a part of a recording so that its splines
// there are those of the whole track, s.
constexpr double kSplineContextS = 1.0;

// Reads and fits the cameras for FindOffsets. A camera whose recording is no
// longer than options.sync_span_s is read and fitted once, whole, and kept;
// a longer one is read in the parts each stage asks for.
class SyncLoader {
 public:
  SyncLoader(const CameraSource& source, const SyncOptions& options) : source_(source), options_(options) {
    whole_data_.resize(source.size());
    whole_fit_.resize(source.size());
  }
  bool IsWhole(int c) const {
    const CameraData& e = source_.Extent(c);
    return e.last_time_s - e.first_time_s <= options_.sync_span_s;
  }
  bool Load(int c, const std::vector<TimeInterval>& intervals, std::shared_ptr<const CameraData>* out,
            std::string* error) {
    if (!IsWhole(c)) return source_.Load(c, intervals, nullptr, out, error);
    if (!whole_data_[c] && !source_.LoadWhole(c, &whole_data_[c], error)) return false;
    *out = whole_data_[c];
    return true;
  }
  // The splines of `data`'s moving markers (set_moving first).
  std::shared_ptr<const FittedCamera> Fit(int c, const CameraData& data) {
    if (IsWhole(c) && whole_fit_[c]) return whole_fit_[c];
    auto fit = std::make_shared<FittedCamera>();
    for (const Track& t : data.tracks) fit->markers.push_back(t.marker);
    fit->splines = FitTrackSplines(data, options_.splines, &moving_);
    if (IsWhole(c)) {
      whole_fit_[c] = fit;
      whole_data_[c].reset();  // the splines are what is needed from now on
    }
    return fit;
  }
  bool LoadFitted(int c, const std::vector<TimeInterval>& intervals, std::shared_ptr<const FittedCamera>* out,
                  std::string* error) {
    if (IsWhole(c) && whole_fit_[c]) {
      *out = whole_fit_[c];
      return true;
    }
    std::shared_ptr<const CameraData> data;
    if (!Load(c, intervals, &data, error)) return false;
    *out = Fit(c, *data);
    return true;
  }
  void set_moving(std::set<std::string> moving) { moving_ = std::move(moving); }

 private:
  const CameraSource& source_;
  const SyncOptions& options_;
  std::set<std::string> moving_;
  std::vector<std::shared_ptr<const CameraData>> whole_data_;
  std::vector<std::shared_ptr<const FittedCamera>> whole_fit_;
};

// The reference windows as camera times t = (t_ref - offset) / rate, each
// widened by margin_s.
std::vector<TimeInterval> MappedWindows(const std::vector<TimeInterval>& windows, const ClockMapping& map,
                                        double margin_s) {
  std::vector<TimeInterval> out;
  for (const TimeInterval& w : windows)
    out.push_back({map.ToCamera(w.begin_s) - margin_s, map.ToCamera(w.end_s) + margin_s});
  return out;
}

// Camera cam's splines in the objective are those of `fit` from now on.
void Attach(Scene* scene, int cam, std::shared_ptr<const FittedCamera> fit) {
  std::fill(scene->splines[cam].begin(), scene->splines[cam].end(), nullptr);
  for (size_t k = 0; k < fit->markers.size(); ++k) {
    const auto m = scene->marker_index.find(fit->markers[k]);
    if (m != scene->marker_index.end() && !fit->splines[k].empty()) scene->splines[cam][m->second] = &fit->splines[k];
  }
  scene->attached[cam] = std::move(fit);
}

// The objective's data: a marker numbering (the reference's markers, by
// name), every camera's splines as first fitted (`fitted`, the reference's
// from ref_data) and the reference points. Returns the number of markers
// left out because they stand still.
int BuildScene(const CameraSource& source, const CameraData& ref_data,
               const std::vector<std::shared_ptr<const FittedCamera>>& fitted, const std::vector<Dlt>& dlts,
               const SyncOptions& options, const std::set<std::string>& moving, Scene* scene) {
  const int nc = static_cast<int>(source.size());
  const int ref = options.reference;
  scene->dlts = &dlts;
  scene->ref = ref;
  scene->num_cameras = nc;
  for (const Track& t : ref_data.tracks) {
    scene->marker_index.emplace(t.marker, static_cast<int>(scene->markers.size()));
    scene->markers.push_back(t.marker);
  }
  scene->splines.assign(nc, std::vector<const TrackSpline*>(scene->markers.size(), nullptr));
  scene->attached.assign(nc, nullptr);
  for (int c = 0; c < nc; ++c) {
    scene->frame_period_s.push_back(source.Extent(c).frame_period_s);
    Attach(scene, c, fitted[c]);
  }
  // Markers that stand still in every camera (a calibration object) say
  // nothing about time and would only dilute R: they are left out (and have
  // no splines).
  int static_markers = 0;
  // Reference points: every sample of a moving reference marker that some
  // other camera also tracks, at the reference's own frame time.
  for (const Track& t : ref_data.tracks) {
    const int m = scene->marker_index[t.marker];
    if (!moving.count(t.marker)) {
      bool seen_elsewhere = false;
      for (int c = 0; c < nc; ++c) seen_elsewhere |= (c != ref && source.Extent(c).Find(t.marker) != nullptr);
      static_markers += seen_elsewhere;
      continue;
    }
    bool shared = false;
    for (int c = 0; c < nc; ++c) shared |= (c != ref && scene->splines[c][m] != nullptr);
    if (!shared || scene->splines[ref][m] == nullptr) continue;
    for (const TrackSample& s : t.samples) {
      double u, v;
      if (!scene->splines[ref][m]->Evaluate(s.time_s, &u, &v)) continue;
      scene->points.push_back({m, s.time_s, ObservationPlanes(dlts[ref], u, v)});
    }
  }
  std::sort(scene->points.begin(), scene->points.end(),
            [](const RefPoint& a, const RefPoint& b) { return a.t_ref < b.t_ref; });
  return static_markers;
}

// R^2 summed over the reference points with every camera at its mapping
// (points that no other camera covers are skipped); *count: points used.
double GlobalR2Sum(const Scene& scene, const std::vector<ClockMapping>& maps, int* count) {
  double sum = 0.0;
  *count = 0;
  std::vector<PlanePair> planes;
  for (const RefPoint& p : scene.points) {
    planes.assign(1, p.ref_planes);
    for (int c = 0; c < scene.num_cameras; ++c) {
      PlanePair pp;
      if (c != scene.ref && scene.Planes(c, p.marker, maps[c].ToCamera(p.t_ref), &pp)) planes.push_back(pp);
    }
    if (planes.size() < 2) continue;
    const double r2 = PointR2(planes);
    if (!std::isnan(r2)) sum += r2, ++*count;
  }
  return sum;
}

}  // namespace

struct RmsDistanceFunction::Data {
  std::vector<Dlt> dlts;
  Scene scene;
};

RmsDistanceFunction::RmsDistanceFunction(const std::vector<CameraData>& cameras, const std::vector<Dlt>& dlts,
                                         const SyncOptions& options)
    : data_(std::make_shared<Data>()) {
  if (cameras.size() < 2 || dlts.size() != cameras.size() || options.reference < 0 ||
      options.reference >= static_cast<int>(cameras.size()))
    return;
  data_->dlts = dlts;
  const std::set<std::string> moving = MovingMarkers(cameras, options.min_motion_px);
  std::vector<std::shared_ptr<const FittedCamera>> fitted;
  for (const CameraData& c : cameras) {
    auto fit = std::make_shared<FittedCamera>();
    for (const Track& t : c.tracks) fit->markers.push_back(t.marker);
    fit->splines = FitTrackSplines(c, options.splines, &moving);
    fitted.push_back(std::move(fit));
  }
  const CamerasInMemory source(cameras);
  BuildScene(source, cameras[options.reference], fitted, data_->dlts, options, moving, &data_->scene);
}

int RmsDistanceFunction::points() const { return static_cast<int>(data_->scene.points.size()); }

double RmsDistanceFunction::operator()(const std::vector<double>& offsets_s) const {
  const Scene& scene = data_->scene;
  if (static_cast<int>(offsets_s.size()) != scene.num_cameras) return kNaN;
  std::vector<ClockMapping> maps(scene.num_cameras);
  for (int c = 0; c < scene.num_cameras; ++c) maps[c].offset_s = offsets_s[c];
  int count = 0;
  const double sum = GlobalR2Sum(scene, maps, &count);
  return count > 0 ? std::sqrt(sum / count) : kNaN;
}

SyncResult FindOffsets(const CameraSource& source, const std::vector<Dlt>& dlts, const SyncOptions& options) {
  SyncResult result;
  result.tolerance_s = options.tolerance_s;
  std::string error;
  const int nc = static_cast<int>(source.size());
  if (!options.IsValid(&error)) {
    result.message = "bad sync options: " + error;
    return result;
  }
  if (nc < 2 || dlts.size() != source.size()) {
    result.message = "synchronisation needs at least 2 cameras, each with a DLT";
    return result;
  }
  if (options.reference < 0 || options.reference >= nc) {
    result.message = "the reference camera index is out of range";
    return result;
  }
  result.reference = options.reference;
  const int ref = options.reference;
  for (int c = 0; c < nc; ++c) {
    CameraSync cs;
    cs.name = source.Extent(c).name;
    cs.is_reference = c == ref;
    cs.frame_period_s = source.Extent(c).frame_period_s;
    result.cameras.push_back(cs);
    if (!(cs.frame_period_s > 0.0)) {
      result.message = cs.name + " has fewer than 2 consecutive frames: cannot tell its frame period";
      return result;
    }
  }

  // The reference's windows (its whole recording when it is short), and
  // every other camera over the same times of its own clock: enough to tell
  // which markers move, and which the cameras share.
  SyncLoader loader(source, options);
  const std::vector<TimeInterval> windows = SyncWindows(source.Extent(ref), options);
  std::vector<std::shared_ptr<const CameraData>> probes(nc);
  std::vector<const CameraData*> probe_pointers;
  for (int c = 0; c < nc; ++c) {
    if (!loader.Load(c, windows, &probes[c], &error)) {
      result.message = error;
      return result;
    }
    probe_pointers.push_back(probes[c].get());
  }
  const std::set<std::string> moving = MovingMarkersOf(probe_pointers, options.min_motion_px);
  loader.set_moving(moving);
  std::vector<std::shared_ptr<const FittedCamera>> fitted;
  for (int c = 0; c < nc; ++c) fitted.push_back(loader.Fit(c, *probes[c]));
  Scene scene;
  const int static_markers = BuildScene(source, *probes[ref], fitted, dlts, options, moving, &scene);
  probes.clear();
  probe_pointers.clear();
  fitted.clear();
  if (scene.points.empty() && static_markers > 0) {
    // An honest answer, not an error: nothing moved, so no offset can be told.
    result.ok = true;
    for (CameraSync& cs : result.cameras)
      if (!cs.is_reference) {
        cs.note = "no marker moves (" + std::to_string(static_markers) +
                  " stand still): the offset cannot be told from a static scene";
        cs.candidates.push_back({0.0, kNaN});
        cs.ci95_s[0] = -std::numeric_limits<double>::infinity();
        cs.ci95_s[1] = std::numeric_limits<double>::infinity();
      }
    result.global_rms_distance = kNaN;
    DecideGenlock(options.tolerance_s, &result);
    return result;
  }
  if (scene.points.empty()) {
    result.message = "no marker is tracked (in runs of at least " + std::to_string(options.splines.min_run_samples) +
                     " frames) by " + result.cameras[ref].name + " and another camera";
    return result;
  }

  // Coarse subset: the points of evenly spread reference frames.
  std::vector<double> frame_times;
  for (const RefPoint& p : scene.points)
    if (frame_times.empty() || p.t_ref != frame_times.back()) frame_times.push_back(p.t_ref);
  const size_t stride = (frame_times.size() + options.coarse_max_frames - 1) / options.coarse_max_frames;
  std::set<double> coarse_frames;
  for (size_t i = 0; i < frame_times.size(); i += stride) coarse_frames.insert(frame_times[i]);
  std::vector<int> coarse_ids;
  for (int id = 0; id < static_cast<int>(scene.points.size()); ++id)
    if (coarse_frames.count(scene.points[id].t_ref)) coarse_ids.push_back(id);

  std::vector<ClockMapping> maps(nc);
  std::vector<int> pair_cams(2);
  std::vector<std::pair<double, double>> range(nc);
  bool any_ambiguous = false;
  const CameraData& ref_extent = source.Extent(ref);
  for (int c = 0; c < nc; ++c) {
    if (c == ref) continue;
    CameraSync& cs = result.cameras[c];
    const CameraData& extent = source.Extent(c);
    // Offsets that keep enough of the recordings overlapping.
    const double len_ref = ref_extent.last_time_s - ref_extent.first_time_s;
    const double len_c = extent.last_time_s - extent.first_time_s;
    const double need = options.min_overlap_fraction * std::min(len_ref, len_c);
    double lo = ref_extent.first_time_s + need - extent.last_time_s;
    double hi = ref_extent.last_time_s - need - extent.first_time_s;
    lo = std::max(lo, -options.max_offset_s);
    hi = std::min(hi, options.max_offset_s);
    range[c] = {lo, hi};
    if (!(lo <= hi)) {
      std::ostringstream os;
      os << cs.name << " cannot overlap " << ref_extent.name << " by " << 100 * options.min_overlap_fraction
         << "% of the shorter recording within the allowed offsets";
      result.message = os.str();
      return result;
    }
    // 1. Coarse scan, one frame of this camera per step: R^2 summed per
    // offset over the coarse points, this camera read in parts of
    // sync_span_s when it is long (each query time counted in the one part
    // whose core holds it).
    const double step = cs.frame_period_s;
    const int steps = std::max(1, static_cast<int>(std::ceil((hi - lo) / step)));
    std::vector<double> r2_sum(steps + 1, 0.0);
    std::vector<int> r2_count(steps + 1, 0);
    const auto scan = [&](double core_begin, double core_end) {
      PlanePair planes[2];
      for (int id : coarse_ids) {
        const RefPoint& p = scene.points[id];
        int k_first = 0, k_last = steps;
        // t = t_ref - o in [core_begin, core_end) for o in (t_ref - core_end, t_ref - core_begin].
        if (std::isfinite(core_end))
          k_first = std::max(0, static_cast<int>(std::floor((p.t_ref - core_end - lo) / step)) - 1);
        if (std::isfinite(core_begin))
          k_last = std::min(steps, static_cast<int>(std::ceil((p.t_ref - core_begin - lo) / step)) + 1);
        planes[0] = p.ref_planes;
        for (int k = k_first; k <= k_last; ++k) {
          const double o = std::min(hi, lo + k * step);
          const double t = p.t_ref - o;
          if (t < core_begin || t >= core_end) continue;
          if (!scene.Planes(c, p.marker, t, &planes[1])) continue;
          const double r2 = PointR2(planes);
          if (std::isnan(r2)) continue;
          r2_sum[k] += r2;
          ++r2_count[k];
        }
      }
    };
    std::shared_ptr<const FittedCamera> fit;
    if (loader.IsWhole(c)) {
      if (!loader.LoadFitted(c, {}, &fit, &error)) {
        result.message = error;
        return result;
      }
      Attach(&scene, c, fit);
      scan(-kInf, kInf);
    } else {
      const double part = options.sync_span_s;
      for (double begin = extent.first_time_s; begin <= extent.last_time_s; begin += part) {
        const bool last_part = begin + part > extent.last_time_s;
        if (!loader.LoadFitted(c, {{begin - kSplineContextS, begin + part + kSplineContextS}}, &fit, &error)) {
          result.message = error;
          return result;
        }
        Attach(&scene, c, fit);
        scan(begin == extent.first_time_s ? -kInf : begin, last_part ? kInf : begin + part);
      }
    }
    std::vector<double> curve_t, curve_r;
    for (int k = 0; k <= steps; ++k) {
      if (r2_count[k] == 0) continue;
      const double o = std::min(hi, lo + k * step);
      curve_t.push_back(o);
      curve_r.push_back(std::sqrt(r2_sum[k] / r2_count[k]));
      cs.curve.emplace_back(o, curve_r.back());
    }
    if (curve_t.empty()) {
      result.message = "no marker is seen by " + cs.name + " and " + ref_extent.name + " at any allowed offset";
      return result;
    }
    // 2. Local minima, lowest first, each refined by its hyperbola.
    std::vector<int> minima;
    for (int k = 0; k < static_cast<int>(curve_r.size()); ++k) {
      const bool left = k == 0 || curve_r[k] <= curve_r[k - 1];
      const bool right = k + 1 == static_cast<int>(curve_r.size()) || curve_r[k] <= curve_r[k + 1];
      if (left && right) minima.push_back(k);
    }
    std::sort(minima.begin(), minima.end(), [&](int a, int b) { return curve_r[a] < curve_r[b]; });
    if (minima.size() > kMaxCandidates) minima.resize(kMaxCandidates);
    pair_cams = {ref, c};
    // Around a candidate the slices look up to twice their widest window
    // away from it.
    const double slice_margin = 2.0 * options.max_window_frames * step + kSplineContextS;
    struct Refined {
      double t0, sigma;
    };
    std::vector<Refined> refined;
    for (int k : minima) {
      ClockMapping at;
      at.offset_s = curve_t[k];
      if (!loader.LoadFitted(c, MappedWindows(windows, at, slice_margin), &fit, &error)) {
        result.message = error;
        return result;
      }
      Attach(&scene, c, fit);
      // On the coarse points: enough to rank the minima.
      const Slice s = FitSlice(scene, maps, pair_cams, c, curve_t[k], options, coarse_ids);
      const double t0 = s.note.empty() ? s.fit.t0_s : curve_t[k];
      // Ranked by R measured at the refined offset, not by the fitted sigma,
      // which a poor fit (a minimum at the edge of the range) can drive to 0.
      int count = 0;
      const double r2_at_t0 = PairR2(scene, coarse_ids, c, t0, &count);
      const double sigma = std::isnan(r2_at_t0) ? curve_r[k] : std::min(curve_r[k], std::sqrt(r2_at_t0));
      // The same basin reached from two grid points: keep the better one.
      bool duplicate = false;
      for (Refined& r : refined)
        if (std::abs(r.t0 - t0) < step) {
          duplicate = true;
          if (sigma < r.sigma) r = {t0, sigma};
          break;
        }
      if (!duplicate) refined.push_back({t0, sigma});
    }
    std::sort(refined.begin(), refined.end(), [](const Refined& a, const Refined& b) { return a.sigma < b.sigma; });
    const double best_sigma = refined.front().sigma;
    for (const Refined& r : refined)
      if (&r == &refined.front() || r.sigma <= options.ambiguity_ratio * std::max(best_sigma, 1e-300))
        cs.candidates.push_back({r.t0, r.sigma});
    maps[c].offset_s = refined.front().t0;
    if (cs.candidates.size() > 1) {
      std::ostringstream os;
      os.precision(6);
      os << cs.candidates.size() << " offsets fit nearly as well (";
      for (size_t i = 0; i < cs.candidates.size(); ++i) os << (i ? ", " : "") << cs.candidates[i].offset_s << " s";
      os << "), as a repetitive movement gives; narrow --max-offset to the one you expect";
      cs.note = os.str();
      any_ambiguous = true;
    }
    // This camera's parts are let go until the final stage.
    Attach(&scene, c, std::make_shared<FittedCamera>());
  }

  // Every camera around the reference windows at its offset, for the rest.
  for (int c = 0; c < nc; ++c) {
    if (c == ref) continue;
    double margin = 2.0 * options.max_window_frames * result.cameras[c].frame_period_s + kSplineContextS;
    // A free rate may move the mapping along the recording (1000 ppm).
    if (options.free_rate)
      margin += 1e-3 * std::max(std::abs(ref_extent.first_time_s), std::abs(ref_extent.last_time_s));
    std::shared_ptr<const FittedCamera> fit;
    if (!loader.LoadFitted(c, MappedWindows(windows, maps[c], margin), &fit, &error)) {
      result.message = error;
      return result;
    }
    Attach(&scene, c, fit);
  }

  // 3. Joint refinement: three or more cameras, or free rates.
  if (nc > 2 || options.free_rate) {
    std::string message;
    if (!RefineJointly(scene, options, &maps, &message)) {
      result.message = message;
      return result;
    }
  }
  // 4. Per camera: the hyperbola at the optimum and its bootstrap interval.
  std::vector<int> all_ids(scene.points.size());
  for (size_t i = 0; i < all_ids.size(); ++i) all_ids[i] = static_cast<int>(i);
  std::vector<int> all_cams(nc);
  for (int c = 0; c < nc; ++c) all_cams[c] = c;
  std::set<int> frames_used_ids;
  std::set<int> markers_used;
  std::set<double> frames_used;
  for (int c = 0; c < nc; ++c) {
    CameraSync& cs = result.cameras[c];
    if (c == ref) continue;
    Slice slice = FitSlice(scene, maps, all_cams, c, maps[c].offset_s, options, all_ids);
    if (cs.note.empty()) cs.note = slice.note;
    cs.rate = maps[c].rate;
    if (slice.note.empty()) {
      cs.offset_s = slice.fit.t0_s;
      cs.sigma = slice.fit.sigma;
      cs.k = slice.fit.k;
      if (!BootstrapInterval(scene, slice, options, cs.ci95_s) && cs.note.empty())
        cs.note = "the 95% interval is wider than the fitted window: the offset is only loosely pinned";
      const double period = cs.frame_period_s;
      if (cs.note.empty() && (cs.offset_s < range[c].first + period || cs.offset_s > range[c].second - period))
        cs.note = "the best offset lies at the edge of the allowed range; widen --max-offset";
    } else {
      cs.offset_s = maps[c].offset_s;
      cs.ci95_s[0] = range[c].first;
      cs.ci95_s[1] = range[c].second;
      if (!slice.mean_r2.empty() && !std::isnan(slice.mean_r2[kSliceGridPoints / 2]))
        cs.sigma = std::sqrt(slice.mean_r2[kSliceGridPoints / 2]);
    }
    if (cs.candidates.empty()) cs.candidates.push_back({cs.offset_s, cs.sigma});
    cs.candidates.front().offset_s = cs.offset_s;
    maps[c].offset_s = cs.offset_s;
    for (int id : slice.point_ids) {
      markers_used.insert(scene.points[id].marker);
      frames_used.insert(scene.points[id].t_ref);
    }
  }
  result.ok = true;
  result.ambiguous = any_ambiguous;
  result.determined = true;
  for (const CameraSync& cs : result.cameras) result.determined &= cs.is_reference || cs.note.empty();
  result.frames_used = static_cast<int>(frames_used.size());
  result.markers_used = static_cast<int>(markers_used.size());

  // R at the final mappings over every point any camera pairs with the reference.
  int count = 0;
  const double sum = GlobalR2Sum(scene, maps, &count);
  result.global_rms_distance = count > 0 ? std::sqrt(sum / count) : kNaN;
  DecideGenlock(options.tolerance_s, &result);
  return result;
}

}  // namespace dltsync
