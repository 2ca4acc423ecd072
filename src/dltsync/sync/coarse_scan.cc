#include "dltsync/sync/coarse_scan.h"

#include <algorithm>
#include <cmath>

#include "dltsync/core/check.h"
#include "dltsync/core/parallel.h"

namespace dltsync {

std::vector<int> CoarsePointIds(const SyncScene& scene, int max_frames) {
  std::vector<int> frames;  // in time order: a rolling shutter's instants stay inside their frames
  for (const RefPoint& p : scene.points)
    if (frames.empty() || p.frame != frames.back()) frames.push_back(p.frame);
  const size_t stride = (frames.size() + max_frames - 1) / max_frames;
  std::set<int> coarse_frames;
  for (size_t i = 0; i < frames.size(); i += stride) coarse_frames.insert(frames[i]);
  std::vector<int> ids;
  for (int id = 0; id < static_cast<int>(scene.points.size()); ++id)
    if (coarse_frames.count(scene.points[id].frame)) ids.push_back(id);
  return ids;
}

bool AllowedOffsets(const CameraData& reference, const CameraData& cam, const SyncOptions& options, double* lo,
                    double* hi) {
  const double len_ref = reference.last_time_s - reference.first_time_s;
  const double len_c = cam.last_time_s - cam.first_time_s;
  const double need = options.min_overlap_fraction * std::min(len_ref, len_c);
  *lo = std::max(reference.first_time_s + need - cam.last_time_s, -options.max_offset_s);
  *hi = std::min(reference.last_time_s - need - cam.first_time_s, options.max_offset_s);
  return *lo <= *hi;
}

CoarseScan::CoarseScan(double lo_s, double hi_s, double step_s)
    : lo_s_(lo_s),
      hi_s_(hi_s),
      step_s_(step_s),
      steps_(std::max(1, static_cast<int>(std::ceil((hi_s - lo_s) / step_s)))) {
  DLTSYNC_CHECK(step_s > 0.0 && lo_s <= hi_s) << "[" << lo_s << ", " << hi_s << "] by " << step_s;
  r2_sum_.assign(steps_ + 1, 0.0);
  r2_weight_.assign(steps_ + 1, 0.0);
}

double CoarseScan::Offset(int k) const { return std::min(hi_s_, lo_s_ + k * step_s_); }

void CoarseScan::AddPoint(const SyncScene& scene, int id, int cam, double core_begin_s, double core_end_s,
                          double* r2_sum, double* r2_weight) const {
  const RefPoint& p = scene.points[id];
  int k_first = 0, k_last = steps_;
  // t = t_ref - o in [core_begin, core_end) for o in (t_ref - core_end, t_ref - core_begin].
  if (std::isfinite(core_end_s))
    k_first = std::max(0, static_cast<int>(std::floor((p.t_ref - core_end_s - lo_s_) / step_s_)) - 1);
  if (std::isfinite(core_begin_s))
    k_last = std::min(steps_, static_cast<int>(std::ceil((p.t_ref - core_begin_s - lo_s_) / step_s_)) + 1);
  PlanePair planes[2];
  planes[0] = p.ref_planes;
  for (int k = k_first; k <= k_last; ++k) {
    const double t = p.t_ref - Offset(k);
    if (t < core_begin_s || t >= core_end_s) continue;
    if (!scene.Planes(cam, p.marker, t, &planes[1])) continue;
    double weight;
    const double r2 = PointR2(planes, &weight);
    if (std::isnan(r2)) continue;
    r2_sum[k] += weight * r2;
    r2_weight[k] += weight;
  }
}

void CoarseScan::Add(const SyncScene& scene, const std::vector<int>& ids, int cam, double core_begin_s,
                     double core_end_s) {
  // The points in a fixed number of consecutive chunks over the cores, each
  // summed apart and the chunks added in order: the same sums on any number
  // of cores.
  constexpr size_t kChunks = 16;
  const size_t bins = r2_sum_.size(), per_chunk = (ids.size() + kChunks - 1) / kChunks;
  std::vector<double> sums(kChunks * bins, 0.0), weights(kChunks * bins, 0.0);
  ParallelFor(kChunks, [&](size_t chunk, unsigned) {
    for (size_t i = chunk * per_chunk; i < std::min(ids.size(), (chunk + 1) * per_chunk); ++i)
      AddPoint(scene, ids[i], cam, core_begin_s, core_end_s, &sums[chunk * bins], &weights[chunk * bins]);
  });
  for (size_t chunk = 0; chunk < kChunks; ++chunk)
    for (size_t k = 0; k < bins; ++k) {
      r2_sum_[k] += sums[chunk * bins + k];
      r2_weight_[k] += weights[chunk * bins + k];
    }
}

std::vector<std::pair<double, double>> CoarseScan::Curve() const {
  std::vector<std::pair<double, double>> curve;
  for (int k = 0; k <= steps_; ++k)
    if (r2_weight_[k] > 0) curve.emplace_back(Offset(k), std::sqrt(r2_sum_[k] / r2_weight_[k]));
  return curve;
}

std::vector<int> LocalMinima(const std::vector<std::pair<double, double>>& curve, size_t max_minima) {
  std::vector<int> minima;
  const int n = static_cast<int>(curve.size());
  for (int k = 0; k < n; ++k) {
    const bool left = k == 0 || curve[k].second <= curve[k - 1].second;
    const bool right = k + 1 == n || curve[k].second <= curve[k + 1].second;
    if (left && right) minima.push_back(k);
  }
  std::sort(minima.begin(), minima.end(), [&](int a, int b) { return curve[a].second < curve[b].second; });
  if (minima.size() > max_minima) minima.resize(max_minima);
  return minima;
}

}  // namespace dltsync
