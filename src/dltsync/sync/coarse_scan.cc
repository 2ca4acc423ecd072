#include "dltsync/sync/coarse_scan.h"

#include <algorithm>
#include <cmath>
#include <limits>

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
  for (int k = k_first; k <= k_last; ++k) {
    const double t = p.t_ref - Offset(k);
    if (t < core_begin_s || t >= core_end_s) continue;
    double r2, weight;
    if (!PairedPointR2(scene, p, cam, t, &r2, &weight)) continue;
    r2_sum[k] += weight * r2;
    r2_weight[k] += weight;
  }
}

void CoarseScan::Add(const SyncScene& scene, const std::vector<int>& ids, int cam, double core_begin_s,
                     double core_end_s) {
  // The chunks over the cores (kChunks). Their sums' storage is kept
  // between calls (a camera read in parts adds once a part): megabytes over
  // a long range, which the allocator would otherwise map afresh each time.
  const size_t bins = r2_sum_.size(), per_chunk = (ids.size() + kChunks - 1) / kChunks;
  chunk_sums_.assign(kChunks * bins, 0.0);
  chunk_weights_.assign(kChunks * bins, 0.0);
  ParallelFor(kChunks, [&](size_t chunk, unsigned) {
    for (size_t i = chunk * per_chunk; i < std::min(ids.size(), (chunk + 1) * per_chunk); ++i)
      AddPoint(scene, ids[i], cam, core_begin_s, core_end_s, &chunk_sums_[chunk * bins], &chunk_weights_[chunk * bins]);
  });
  for (size_t chunk = 0; chunk < kChunks; ++chunk)
    for (size_t k = 0; k < bins; ++k) {
      r2_sum_[k] += chunk_sums_[chunk * bins + k];
      r2_weight_[k] += chunk_weights_[chunk * bins + k];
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

std::vector<std::vector<int>> FineGroups(const std::vector<int>& ids) {
  const size_t n = ids.size(), groups = std::min<size_t>(kFineGroups, n);
  std::vector<std::vector<int>> out(groups);
  for (size_t i = 0; i < n; ++i) out[i * groups / n].push_back(ids[i]);
  return out;
}

FineLook::FineLook(const SyncScene& scene, const std::vector<int>& ids, const std::vector<double>& minima_s,
                   double step_s, double lo_s, double hi_s, double max_drift)
    : groups_of_ids_(FineGroups(ids)),
      minimum_s_(minima_s),
      fine_step_s_(step_s / kFineDivisions),
      lo_s_(lo_s),
      hi_s_(hi_s) {
  DLTSYNC_CHECK(step_s > 0.0 && max_drift >= 0.0) << "step " << step_s << ", drift " << max_drift;
  if (ids.empty()) return;
  for (const std::vector<int>& group : groups_of_ids_) {
    double sum = 0.0;
    for (int id : group) sum += scene.points[id].t_ref;
    centre_time_s_ += sum;
    group_time_s_.push_back(sum / static_cast<double>(group.size()));
  }
  centre_time_s_ /= static_cast<double>(ids.size());
  double furthest_s = 0.0;
  for (double t : group_time_s_) {
    furthest_s = std::max(furthest_s, std::abs(t - centre_time_s_));
    reach_.push_back(kFineDivisions / 2 +
                     static_cast<int>(std::ceil(max_drift * std::abs(t - centre_time_s_) / fine_step_s_)));
  }
  if (furthest_s > 0.0 && max_drift > 0.0) {
    drift_step_ = fine_step_s_ / furthest_s;
    drift_steps_ = static_cast<int>(std::floor(max_drift / drift_step_ + 1e-9));
  }
  size_t bins = 0;
  for (size_t m = 0; m < minimum_s_.size(); ++m)
    for (int g = 0; g < groups(); ++g) {
      base_.push_back(bins);
      bins += 2 * reach_[g] + 1;
    }
  r2_sum_.assign(bins, 0.0);
  r2_weight_.assign(bins, 0.0);
}

void FineLook::Add(const SyncScene& scene, int cam, double core_begin_s, double core_end_s) {
  // Each minimum's bins for each group are its own: the pairs over the
  // cores, each summing its points in order (the same sums on any number of
  // cores).
  ParallelFor(minimum_s_.size() * groups(), [&](size_t task, unsigned) {
    const size_t m = task / groups();
    const int g = static_cast<int>(task % groups());
    for (int id : groups_of_ids_[g]) {
      const RefPoint& p = scene.points[id];
      for (int j = -reach_[g]; j <= reach_[g]; ++j) {
        const double t = p.t_ref - (minimum_s_[m] + j * fine_step_s_);
        if (t < core_begin_s || t >= core_end_s) continue;
        double r2, weight;
        if (!PairedPointR2(scene, p, cam, t, &r2, &weight)) continue;
        r2_sum_[Bin(m, g, j)] += weight * r2;
        r2_weight_[Bin(m, g, j)] += weight;
      }
    }
  });
}

std::vector<CoarseSeed> FineLook::Seeds() const {
  std::vector<CoarseSeed> seeds;
  const int half = kFineDivisions / 2;
  for (size_t m = 0; m < minimum_s_.size() && groups() > 0; ++m) {
    // (sum W r^2, sum W) on the lines through x_m + i * fine step with
    // slope k * drift step, i in [-half, half], k in [-drift_steps, drift_steps].
    const int lines_i = 2 * half + 1;
    std::vector<std::pair<double, double>> sums(lines_i * (2 * drift_steps_ + 1), {0.0, 0.0});
    double most_weight = 0.0;
    for (int k = -drift_steps_; k <= drift_steps_; ++k)
      for (int i = -half; i <= half; ++i) {
        auto& [sum, weight] = sums[(k + drift_steps_) * lines_i + i + half];
        for (int g = 0; g < groups(); ++g) {
          const double shift = k * drift_step_ * (group_time_s_[g] - centre_time_s_) / fine_step_s_;
          const size_t bin = Bin(m, g, i + static_cast<int>(std::lround(shift)));
          sum += r2_sum_[bin];
          weight += r2_weight_[bin];
        }
        most_weight = std::max(most_weight, weight);
      }
    if (!(most_weight > 0.0)) continue;
    CoarseSeed best;
    best.r = std::numeric_limits<double>::infinity();
    for (int k = -drift_steps_; k <= drift_steps_; ++k)
      for (int i = -half; i <= half; ++i) {
        const auto& [sum, weight] = sums[(k + drift_steps_) * lines_i + i + half];
        const double x = minimum_s_[m] + i * fine_step_s_;
        if (weight < 0.5 * most_weight || x < lo_s_ || x > hi_s_) continue;
        const double r = std::sqrt(sum / weight);
        if (!(r < best.r)) continue;
        const double eps = k * drift_step_;
        best.r = r;
        best.map.rate = 1.0 + eps;
        // The local offset at T_c is x: T_c - (T_c - offset) / rate = x.
        best.map.offset_s = x - eps * (centre_time_s_ - x);
      }
    if (std::isfinite(best.r)) seeds.push_back(best);
  }
  std::sort(seeds.begin(), seeds.end(), [](const CoarseSeed& a, const CoarseSeed& b) { return a.r < b.r; });
  return seeds;
}

}  // namespace dltsync
