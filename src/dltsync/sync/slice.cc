#include "dltsync/sync/slice.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dltsync/core/check.h"
#include "dltsync/core/parallel.h"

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

bool RankCandidates(const SyncScene& scene, int cam, const std::vector<std::pair<double, double>>& curve,
                    const std::vector<int>& minima, const std::vector<int>& coarse_ids, const SyncOptions& options,
                    const AttachAround& attach_around, std::vector<OffsetCandidate>* candidates, std::string* error) {
  const double step = scene.frame_period_s[cam];
  const std::vector<int> pair_cams = {scene.ref, cam};
  const std::vector<ClockMapping> maps(scene.num_cameras);
  struct Refined {
    double t0, sigma;
  };
  std::vector<Refined> refined;
  for (int k : minima) {
    const double at = curve[k].first;
    if (!attach_around(at, error)) return false;
    // On the coarse points: enough to rank the minima.
    const Slice s = FitSlice(scene, maps, pair_cams, cam, at, options, coarse_ids);
    const double t0 = s.note.empty() ? s.fit.t0_s : at;
    // Ranked by R measured at the refined offset, not by the fitted sigma,
    // which a poor fit (a minimum at the edge of the range) can drive to 0.
    int count = 0;
    const double r2_at_t0 = PairR2(scene, coarse_ids, cam, t0, &count);
    const double sigma = std::isnan(r2_at_t0) ? curve[k].second : std::min(curve[k].second, std::sqrt(r2_at_t0));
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
  candidates->clear();
  for (const Refined& r : refined)
    if (&r == &refined.front() || r.sigma <= options.ambiguity_ratio * std::max(best_sigma, 1e-300))
      candidates->push_back({r.t0, r.sigma});
  return true;
}

}  // namespace dltsync
