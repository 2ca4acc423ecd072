#include "dltsync/sync/bootstrap.h"

#include <algorithm>
#include <map>
#include <set>
#include <string>

#include "dltsync/core/parallel.h"
#include "dltsync/sync/joint_refinement.h"

namespace dltsync {
namespace {
constexpr int kMaxBootstrapBlocks = 40;
constexpr int kMinBlockFrames = 5;

// The [2.5%, 97.5%] quantiles of samples (sorted here).
std::array<double, 2> Quantiles95(std::vector<double> samples) {
  std::sort(samples.begin(), samples.end());
  const auto quantile = [&](double q) {
    return samples[std::min<size_t>(samples.size() - 1, static_cast<size_t>(q * samples.size()))];
  };
  return {quantile(0.025), quantile(0.975)};
}
}  // namespace

TwoWayResampler::TwoWayResampler(const SyncScene& scene, const std::vector<int>& point_ids, std::uint32_t seed)
    : rng_(seed) {
  double t_first = scene.points[point_ids.front()].t_ref, t_last = t_first;
  std::set<int> frames;
  std::map<int, int> marker_slot;
  for (int id : point_ids) {
    const double t = scene.points[id].t_ref;
    t_first = std::min(t_first, t), t_last = std::max(t_last, t);
    frames.insert(scene.points[id].frame);
    marker_slot.emplace(scene.points[id].marker, 0);
  }
  int slot = 0;
  for (auto& [marker, index] : marker_slot) index = slot++;
  num_markers_ = slot;
  num_blocks_ = std::clamp<int>(static_cast<int>(frames.size()) / kMinBlockFrames, 1, kMaxBootstrapBlocks);
  const double block_s = (t_last - t_first) / num_blocks_;
  for (int id : point_ids) {
    const double t = scene.points[id].t_ref;
    block_of_.push_back(block_s > 0.0 ? std::min(num_blocks_ - 1, static_cast<int>((t - t_first) / block_s)) : 0);
    marker_of_.push_back(marker_slot[scene.points[id].marker]);
  }
  block_weight_.resize(num_blocks_);
  marker_weight_.resize(num_markers_);
  multiplicity_.resize(point_ids.size());
}

const std::vector<int>& TwoWayResampler::Draw() {
  std::uniform_int_distribution<int> pick_block(0, num_blocks_ - 1), pick_marker(0, num_markers_ - 1);
  std::fill(block_weight_.begin(), block_weight_.end(), 0);
  std::fill(marker_weight_.begin(), marker_weight_.end(), 0);
  for (int k = 0; k < num_blocks_; ++k) ++block_weight_[pick_block(rng_)];
  for (int k = 0; k < num_markers_; ++k) ++marker_weight_[pick_marker(rng_)];
  for (size_t i = 0; i < multiplicity_.size(); ++i)
    multiplicity_[i] = block_weight_[block_of_[i]] * marker_weight_[marker_of_[i]];
  return multiplicity_;
}

bool BootstrapInterval(const SyncScene& scene, const Slice& slice, const SyncOptions& options, double ci[2]) {
  if (options.bootstrap_replicates == 0) {
    ci[0] = ci[1] = slice.fit.t0_s;
    return true;
  }
  TwoWayResampler resampler(scene, slice.point_ids, options.seed + 7919u * static_cast<unsigned>(slice.cam));
  std::vector<double> t0;
  int failures = 0;
  std::vector<double> r2(kSliceGridPoints);
  const double lo = slice.grid_s.front(), hi = slice.grid_s.back();
  for (int rep = 0; rep < options.bootstrap_replicates; ++rep) {
    const std::vector<int>& multiplicity = resampler.Draw();
    std::fill(r2.begin(), r2.end(), 0.0);
    long count = 0;
    for (size_t i = 0; i < multiplicity.size(); ++i) {
      if (multiplicity[i] == 0) continue;
      for (int g = 0; g < kSliceGridPoints; ++g) r2[g] += multiplicity[i] * slice.r2[i][g];
      count += multiplicity[i];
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
  const std::array<double, 2> q = Quantiles95(t0);
  ci[0] = q[0];
  ci[1] = q[1];
  return failures <= 0.025 * options.bootstrap_replicates;
}

bool BootstrapJoint(const SyncScene& scene, const std::vector<ClockMapping>& maps, const SyncOptions& options,
                    std::vector<JointInterval>* ci) {
  const int nc = scene.num_cameras, replicates = options.rate_bootstrap_replicates;
  if (replicates <= 0 || scene.points.empty()) return false;
  std::vector<int> ids(scene.points.size());
  for (size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int>(i);
  // The draws in order, then the refinements over the cores, each into
  // its own place: the same replicates as one after another.
  TwoWayResampler resampler(scene, ids, options.seed + 104729u);
  std::vector<std::vector<int>> multiplicities;
  for (int rep = 0; rep < replicates; ++rep) multiplicities.push_back(resampler.Draw());
  std::vector<std::vector<ClockMapping>> replicated(replicates, maps);
  std::vector<char> solved(replicates, 0);
  ParallelFor(replicates, [&](size_t rep, unsigned) {
    std::string message;
    solved[rep] = RefineJointly(scene, options, &replicated[rep], &message, &multiplicities[rep]);
  });
  std::vector<std::vector<ClockMapping>> drawn(nc);
  int failures = 0;
  for (int rep = 0; rep < replicates; ++rep) {
    if (!solved[rep]) {
      ++failures;
      continue;
    }
    for (int c = 0; c < nc; ++c) drawn[c].push_back(replicated[rep][c]);
  }
  if (failures > 0.025 * replicates) return false;
  ci->assign(nc, {});
  for (int c = 0; c < nc; ++c) {
    const auto quantiles = [&](double ClockMapping::*field) {
      std::vector<double> x;
      for (const ClockMapping& m : drawn[c]) x.push_back(m.*field);
      return Quantiles95(x);
    };
    (*ci)[c] = {quantiles(&ClockMapping::offset_s), quantiles(&ClockMapping::rate),
                quantiles(&ClockMapping::line_time_s)};
  }
  return true;
}

}  // namespace dltsync
