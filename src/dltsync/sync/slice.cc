#include "dltsync/sync/slice.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dltsync/core/check.h"
#include "dltsync/core/parallel.h"
#include "dltsync/sync/line_fit.h"

namespace dltsync {
namespace {

// One point's W r^2 on the grid of var's offsets, into *r2, and its weight
// W; false when var does not see the point's marker over the whole grid or
// a grid point fails.
bool RowOf(const SyncScene& scene, const std::vector<ClockMapping>& maps, const std::vector<int>& cams, int var,
           const std::vector<double>& grid_s, const RefPoint& p, std::vector<PlanePair>* planes,
           std::array<double, kSliceGridPoints>* r2, double* weight) {
  const ClockMapping& m = maps[var];
  const double t_lo = (p.t_ref - grid_s.back()) / m.rate, t_hi = (p.t_ref - grid_s.front()) / m.rate;
  if (scene.RunCovering(var, p.marker, t_lo, t_hi) == nullptr) return false;
  planes->clear();
  planes->push_back(p.ref_planes);
  for (int c : cams) {
    if (c == var || c == scene.ref) continue;
    PlanePair pp;
    if (scene.Planes(c, p.marker, maps[c].ToCamera(p.t_ref), &pp)) planes->push_back(pp);
  }
  planes->emplace_back();
  double weights[kSliceGridPoints];
  for (int g = 0; g < kSliceGridPoints; ++g) {
    scene.Planes(var, p.marker, (p.t_ref - grid_s[g]) / m.rate, &planes->back());
    (*r2)[g] = PointR2(*planes, &weights[g]);
    if (std::isnan((*r2)[g])) return false;
  }
  // One weight for the point across the window, so that R^2's curve is
  // the points' r^2 alone (the weight varies little over a few frames).
  *weight = weights[kSliceGridPoints / 2];
  for (double& value : *r2) value *= *weight;
  return true;
}

// With a free rate, the clock through the groups of coarse points
// (FineGroups) of a slice at clock `at`: each group's offset o_g at at's
// rate r (the vertex of the hyperbola through its rows of the slice) is
// fitted by o + d * t_g, t_g the group's mean camera time; at the true clock
// r* t + o*, o_g = o* + (r* - r) t_g, so the clock is r + d, o. `at` where
// fewer than 2 groups pin theirs inside the slice, or where the line leaves
// the drift the fine look allows.
ClockMapping ClockThroughGroups(const SyncScene& scene, const Slice& slice, const ClockMapping& at,
                                const std::vector<int>& coarse_ids) {
  const std::vector<std::vector<int>> groups = FineGroups(coarse_ids);
  std::vector<int> group_of(scene.points.size(), -1);
  for (size_t g = 0; g < groups.size(); ++g)
    for (int id : groups[g]) group_of[id] = static_cast<int>(g);
  std::vector<std::vector<double>> sums(groups.size(), std::vector<double>(kSliceGridPoints, 0.0));
  std::vector<double> t_ref(groups.size(), 0.0), count(groups.size(), 0.0);
  for (size_t k = 0; k < slice.point_ids.size(); ++k) {
    const int g = group_of[slice.point_ids[k]];
    if (g < 0) continue;
    for (int i = 0; i < kSliceGridPoints; ++i) sums[g][i] += slice.r2[k][i];
    t_ref[g] += scene.points[slice.point_ids[k]].t_ref;
    count[g] += 1.0;
  }
  std::vector<double> t, o;
  for (size_t g = 0; g < groups.size(); ++g) {
    if (count[g] < 3) continue;
    const HyperbolaFit fit = FitHyperbola(slice.grid_s, sums[g]);
    if (!fit.ok || fit.t0_s < slice.grid_s.front() || fit.t0_s > slice.grid_s.back()) continue;
    o.push_back(fit.t0_s);
    t.push_back(at.ToCamera(t_ref[g] / count[g]));
  }
  if (t.size() < 2 || t.front() == t.back()) return at;
  // Unweighted: the groups hold about as many points each.
  const LineFit line = FitLine(t, o, std::vector<double>(t.size(), 1.0), 0.0, true);
  ClockMapping clock = at;
  clock.rate = at.rate + line.slope;
  clock.offset_s = line.intercept;
  return std::abs(clock.rate - 1.0) <= kFineMaxDrift ? clock : at;
}

}  // namespace

Slice TabulateSlice(const SyncScene& scene, const std::vector<ClockMapping>& maps, const std::vector<int>& cams,
                    int var, double centre_s, double half_width_s, const std::vector<int>& point_ids, Slice&& storage) {
  DLTSYNC_CHECK(var != scene.ref && var >= 0 && var < scene.num_cameras) << "camera " << var;
  DLTSYNC_CHECK(static_cast<int>(maps.size()) == scene.num_cameras) << maps.size() << " mappings";
  Slice slice;
  slice.r2 = std::move(storage.r2);
  slice.point_ids = std::move(storage.point_ids);
  slice.r2.clear();
  slice.point_ids.clear();
  slice.cam = var;
  for (int g = 0; g < kSliceGridPoints; ++g)
    slice.grid_s.push_back(centre_s + half_width_s * (2.0 * g / (kSliceGridPoints - 1) - 1.0));
  // Each point's row, computed over the cores in chunks into its place,
  // then the rows used moved up in point order (the sums below then add in
  // the same order as one loop). One allocation of the rows: a slice of
  // every point is hundreds of kB, which the allocator would otherwise map
  // afresh, page by page, at each of the search's slices.
  slice.r2.resize(point_ids.size());
  std::vector<double> weights(point_ids.size());
  std::vector<char> used(point_ids.size());
  constexpr size_t kChunk = 64;
  ParallelFor((point_ids.size() + kChunk - 1) / kChunk, [&](size_t chunk, unsigned) {
    std::vector<PlanePair> planes;
    for (size_t k = chunk * kChunk; k < std::min(point_ids.size(), (chunk + 1) * kChunk); ++k)
      used[k] =
          RowOf(scene, maps, cams, var, slice.grid_s, scene.points[point_ids[k]], &planes, &slice.r2[k], &weights[k]);
  });
  double weight_sum = 0.0;  // of the points used: R^2 = sum W r^2 / sum W
  slice.point_ids.reserve(point_ids.size());
  for (size_t k = 0; k < point_ids.size(); ++k) {
    if (!used[k]) continue;
    slice.r2[slice.point_ids.size()] = slice.r2[k];
    slice.point_ids.push_back(point_ids[k]);
    weight_sum += weights[k];
  }
  slice.r2.resize(slice.point_ids.size());
  slice.mean_r2.assign(kSliceGridPoints, kNaN);
  if (slice.point_ids.empty()) return slice;
  for (int g = 0; g < kSliceGridPoints; ++g) {
    double s = 0.0;
    for (const auto& row : slice.r2) s += row[g];
    slice.mean_r2[g] = s / weight_sum;
  }
  const double centre = slice.mean_r2[kSliceGridPoints / 2];
  const double edges = 0.5 * (slice.mean_r2.front() + slice.mean_r2.back());
  slice.relative_rise = centre > 0.0 ? (edges - centre) / centre : (edges > 0.0 ? 1e30 : 0.0);
  slice.fit = FitHyperbola(slice.grid_s, slice.mean_r2);
  return slice;
}

Slice FitSlice(const SyncScene& scene, const std::vector<ClockMapping>& maps, const std::vector<int>& cams, int var,
               double centre_s, const SyncOptions& options, const std::vector<int>& point_ids) {
  const double period = scene.frame_period_s[var];
  double w = period;
  Slice slice = TabulateSlice(scene, maps, cams, var, centre_s, w, point_ids);
  while (!slice.point_ids.empty() && slice.relative_rise < kMinRise && w < options.max_window_frames * period) {
    w *= 2.0;
    slice = TabulateSlice(scene, maps, cams, var, centre_s, w, point_ids, std::move(slice));
  }
  for (int pass = 0; pass < 2 && slice.fit.ok && slice.relative_rise >= kMinRise; ++pass) {
    const double w_target =
        std::clamp(slice.fit.k > 0.0 ? std::sqrt(kTargetRise) * slice.fit.sigma / slice.fit.k : 0.0, period / 16, w);
    const double c = std::clamp(slice.fit.t0_s, centre_s - w, centre_s + w);
    if (w_target > 0.7 * w && std::abs(c - centre_s) < 0.25 * w) break;
    centre_s = c;
    w = w_target;
    slice = TabulateSlice(scene, maps, cams, var, centre_s, w, point_ids, std::move(slice));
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

namespace {

// One seed refined by its hyperbola on the coarse points (enough to rank
// the minima), with a free rate at the clock through its groups. Its R is
// measured at the mapping it gives, not the fitted sigma, which a poor fit
// (a minimum at the edge of the range) can drive to 0; where the
// refinement made R worse, the seed's own mapping and R there are kept.
OffsetCandidate RefineSeed(const SyncScene& scene, int cam, const CoarseSeed& seed, const std::vector<int>& coarse_ids,
                           const SyncOptions& options) {
  const std::vector<int> pair_cams = {scene.ref, cam};
  std::vector<ClockMapping> maps(scene.num_cameras);
  maps[cam] = seed.map;
  Slice slice = FitSlice(scene, maps, pair_cams, cam, seed.map.offset_s, options, coarse_ids);
  if (options.free_rate && slice.note.empty()) {
    maps[cam] = ClockThroughGroups(scene, slice, seed.map, coarse_ids);
    if (maps[cam].rate != seed.map.rate)
      slice = FitSlice(scene, maps, pair_cams, cam, maps[cam].offset_s, options, coarse_ids);
  }
  if (slice.note.empty()) maps[cam].offset_s = slice.fit.t0_s;
  int count = 0;
  const double r = std::sqrt(PairR2(scene, coarse_ids, cam, maps[cam], &count));
  if (r <= seed.r) return {maps[cam].offset_s, r, maps[cam].rate};
  const double r_seed = std::sqrt(PairR2(scene, coarse_ids, cam, seed.map, &count));
  return {seed.map.offset_s, std::isnan(r_seed) ? seed.r : r_seed, seed.map.rate};
}

}  // namespace

bool RankCandidates(const SyncScene& scene, int cam, const std::vector<CoarseSeed>& seeds,
                    const std::vector<int>& coarse_ids, const SyncOptions& options, const AttachAround& attach_around,
                    std::vector<OffsetCandidate>* candidates, std::string* error) {
  const double step = scene.frame_period_s[cam];
  // The best seeds in the order of their offsets: neighbours share what
  // attach_around reads.
  std::vector<CoarseSeed> first(seeds.begin(), seeds.begin() + std::min<size_t>(seeds.size(), kMaxCandidates));
  std::sort(first.begin(), first.end(),
            [](const CoarseSeed& a, const CoarseSeed& b) { return a.map.offset_s < b.map.offset_s; });
  const double run_s = options.sync_span_s / options.sync_windows;
  std::vector<OffsetCandidate> refined;
  size_t run_end = 0;
  for (size_t s = 0; s < first.size(); ++s) {
    const CoarseSeed& seed = first[s];
    if (s == run_end) {
      while (run_end < first.size() && first[run_end].map.offset_s - seed.map.offset_s <= run_s) ++run_end;
      if (!attach_around(seed.map, first[run_end - 1].map, error)) return false;
    }
    const OffsetCandidate candidate = RefineSeed(scene, cam, seed, coarse_ids, options);
    // The same basin reached from two seeds: keep the better one.
    bool duplicate = false;
    for (OffsetCandidate& c : refined)
      if (std::abs(c.offset_s - candidate.offset_s) < step) {
        duplicate = true;
        if (candidate.global_rms_distance < c.global_rms_distance) c = candidate;
        break;
      }
    if (!duplicate) refined.push_back(candidate);
  }
  if (refined.empty()) {
    *error = "no seed of the coarse scan reaches any marker";
    return false;
  }
  std::sort(refined.begin(), refined.end(), [](const OffsetCandidate& a, const OffsetCandidate& b) {
    return a.global_rms_distance < b.global_rms_distance;
  });
  const double best = refined.front().global_rms_distance;
  candidates->clear();
  for (const OffsetCandidate& c : refined)
    if (&c == &refined.front() || c.global_rms_distance <= options.ambiguity_ratio * std::max(best, 1e-300))
      candidates->push_back(c);
  return true;
}

}  // namespace dltsync
