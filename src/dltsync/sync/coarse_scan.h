// Step 1 of the offset search: the coarse scan of R against one camera's
// offset, paired with the reference alone, one frame of that camera a step
// over every allowed offset, on the points of a subset of reference frames;
// its local minima; and the fine look at the best of them (FineLook), whose
// best few the hyperbola refines (slice.h). Units: seconds, object units.
#pragma once

#include <utility>
#include <vector>

#include "dltsync/core/digitised.h"
#include "dltsync/core/sync_types.h"
#include "dltsync/sync/objective.h"
#include "dltsync/sync/offset_search.h"

namespace dltsync {

// At most this many seeds are refined per camera (slice.h).
constexpr int kMaxCandidates = 16;
// At most this many of the coarse curve's lowest minima are looked at finely.
constexpr int kFineMinima = 64;
// The fine look's offsets: this many a coarse step.
constexpr int kFineDivisions = 8;
// The reference frames of the coarse points in this many groups of
// consecutive frames, each of which the fine look may shift by the drift.
constexpr int kFineGroups = 6;
// With a free rate, the fine look allows clocks this far from the stated
// rate: the worst phone seen here and 29.97 frames/s stamped as 30, a tenth
// of the bound of any camera clock (drift.h kMaxClockDrift). Clocks further
// off are left to the windows searched alone (recording_clock.h).
constexpr double kFineMaxDrift = 1e-3;

// The points of at most max_frames reference frames, evenly spread.
std::vector<int> CoarsePointIds(const SyncScene& scene, int max_frames);

// The offsets [*lo, *hi] of cam that keep options.min_overlap_fraction of
// the shorter recording overlapping the reference, within
// +/-options.max_offset_s. False when there are none.
bool AllowedOffsets(const CameraData& reference, const CameraData& cam, const SyncOptions& options, double* lo,
                    double* hi);

// R^2 summed per offset lo + k * step (k = 0..steps, the last at hi).
// Preconditions (DLTSYNC_CHECK): lo <= hi, step > 0.
class CoarseScan {
 public:
  CoarseScan(double lo_s, double hi_s, double step_s);
  // Adds the points of ids whose camera time t_ref - offset lies in
  // [core_begin_s, core_end_s) (a camera read in parts counts each time in
  // the one part whose core holds it), cam's splines as attached now; the
  // points are shared out over the cores.
  void Add(const SyncScene& scene, const std::vector<int>& ids, int cam, double core_begin_s, double core_end_s);
  // (offset, R) at every offset that some point reached.
  std::vector<std::pair<double, double>> Curve() const;

 private:
  double Offset(int k) const;
  // One point's R^2 and weight added into the bins r2_sum, r2_weight.
  void AddPoint(const SyncScene& scene, int id, int cam, double core_begin_s, double core_end_s, double* r2_sum,
                double* r2_weight) const;
  // The points in this many consecutive chunks, each summed apart and the
  // chunks added in order: the same sums on any number of cores.
  static constexpr size_t kChunks = 16;
  double lo_s_, hi_s_, step_s_;
  int steps_;
  std::vector<double> r2_sum_;
  std::vector<double> r2_weight_;                   // sum of the points' weights W (objective.h)
  std::vector<double> chunk_sums_, chunk_weights_;  // kChunks rows of bins, reused by each Add
};

// Indices of the curve's local minima, lowest R first, at most max_minima.
std::vector<int> LocalMinima(const std::vector<std::pair<double, double>>& curve, size_t max_minima);

// The ids (in time order, as CoarsePointIds gives them) in kFineGroups runs
// of consecutive points, or fewer when there are fewer points.
std::vector<std::vector<int>> FineGroups(const std::vector<int>& ids);

// Where the refinement of a minimum starts: the camera's clock and R there.
struct CoarseSeed {
  ClockMapping map;
  double r = 0.0;
};

// Step 1b: the coarse curve's best minima looked at again, free of the
// grid's phase and, with a free rate, of a clock's drift. The coarse grid
// leaves the truth up to half a step from its nearest offset, where fast
// motion scores k * step / 2 (k the hyperbola's slope, object units a
// second): above near repeats of a movement whose grid points happen to fall
// closer. And a clock that runs at 1 + eps moves the local offset by
// eps * (T_g - T_c) between reference times T_g and T_c, so that at rate 1 no
// one offset fits frames far apart (15 ms over 5 minutes at +50 ppm). So
// around each minimum x_m, R^2 is tabulated per group g of the coarse
// points (kFineGroups groups of consecutive reference frames, mean time
// T_g; T_c the points' mean time) on offsets step / kFineDivisions apart,
// over x_m +/- step / 2 widened by max_drift * |T_g - T_c|; and the minimum
// is scored at the best line through the groups,
//   R^2(x, eps) = sum_g S_g(x + eps (T_g - T_c)) / sum_g W_g(...),
// S_g and W_g the group's sums of W r^2 and of W (objective.h) at its
// nearest tabulated offset, over x within x_m +/- step / 2 and |eps| <=
// max_drift on a grid that moves the furthest group by one fine offset a
// step; only where the weight is at least half the minimum's largest.
class FineLook {
 public:
  // minima_s: the coarse offsets to look around; the camera's offsets are
  // kept within [lo_s, hi_s]. Preconditions (DLTSYNC_CHECK): step_s > 0,
  // max_drift >= 0.
  FineLook(const SyncScene& scene, const std::vector<int>& ids, const std::vector<double>& minima_s, double step_s,
           double lo_s, double hi_s, double max_drift);
  // As CoarseScan::Add, for the ids given to the constructor.
  void Add(const SyncScene& scene, int cam, double core_begin_s, double core_end_s);
  // One seed per minimum that some point reached, lowest R first: the
  // mapping t_ref = (1 + eps) t + offset whose local offset at T_c is x.
  std::vector<CoarseSeed> Seeds() const;

 private:
  // Offsets of group g around minimum m: minimum_s_[m] + j * fine_step_s_,
  // |j| <= reach_[g]; their bins from base_[m][g].
  size_t Bin(size_t m, int g, int j) const { return base_[m * groups() + g] + j + reach_[g]; }
  int groups() const { return static_cast<int>(groups_of_ids_.size()); }
  std::vector<std::vector<int>> groups_of_ids_;
  std::vector<double> group_time_s_;
  std::vector<int> reach_;  // per group
  std::vector<size_t> base_;
  std::vector<double> minimum_s_;
  double fine_step_s_, lo_s_, hi_s_, centre_time_s_ = 0.0, drift_step_ = 0.0;
  int drift_steps_ = 0;
  std::vector<double> r2_sum_, r2_weight_;
};

}  // namespace dltsync
