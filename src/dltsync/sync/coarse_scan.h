// Step 1 of the offset search: the coarse scan of R against one camera's
// offset, paired with the reference alone, one frame of that camera a step
// over every allowed offset, on the points of a subset of reference frames;
// and its local minima, the candidates that the hyperbola refines (slice.h).
// Units: seconds, object units.
#pragma once

#include <utility>
#include <vector>

#include "dltsync/core/digitised.h"
#include "dltsync/sync/objective.h"
#include "dltsync/sync/offset_search.h"

namespace dltsync {

// At most this many minima are refined per camera.
constexpr int kMaxCandidates = 6;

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
  double lo_s_, hi_s_, step_s_;
  int steps_;
  std::vector<double> r2_sum_;
  std::vector<double> r2_weight_;  // sum of the points' weights W (objective.h)
};

// Indices of the curve's local minima, lowest R first, at most max_minima.
std::vector<int> LocalMinima(const std::vector<std::pair<double, double>>& curve, size_t max_minima);

}  // namespace dltsync
