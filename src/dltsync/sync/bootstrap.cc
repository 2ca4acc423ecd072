#include "dltsync/sync/bootstrap.h"

#include <algorithm>
#include <map>
#include <random>
#include <set>

namespace dltsync {
namespace {
constexpr int kMaxBootstrapBlocks = 40;
constexpr int kMinBlockFrames = 5;
}  // namespace

bool BootstrapInterval(const SyncScene& scene, const Slice& slice, const SyncOptions& options, double ci[2]) {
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

}  // namespace dltsync
