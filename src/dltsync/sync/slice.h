// Refinement by the hyperbola (Yeadon & King): near a minimum,
//   R^2(t) = sigma^2 + k^2 (t - t0)^2
// against one camera's offset t (s), the others held at their mappings.
// A Slice tabulates every point's r^2 on kSliceGridPoints offsets across a
// window, so that the bootstrap (bootstrap.h) can resample the points; the
// window grows from one frame until R^2 rises kMinRise-fold at its edges,
// then narrows to where it rises about kTargetRise-fold (fast motion leaves
// the hyperbola's regime sooner) and is re-centred on the vertex.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "dltsync/sync/coarse_scan.h"
#include "dltsync/sync/hyperbola.h"
#include "dltsync/sync/objective.h"
#include "dltsync/sync/offset_search.h"

namespace dltsync {

constexpr int kSliceGridPoints = 11;
constexpr double kMinRise = 3.0;
constexpr double kTargetRise = 10.0;

// R^2 against the offset of one camera with every other camera held at its
// mapping, on a fixed set of points (those the varying camera covers over the
// whole window), tabulated per point so that the bootstrap can resample.
struct Slice {
  int cam = 0;
  std::vector<double> grid_s;                            // offsets of the varying camera
  std::vector<int> point_ids;                            // points used
  std::vector<std::array<double, kSliceGridPoints>> r2;  // per point, per grid offset: W r^2 (objective.h)
  std::vector<double> mean_r2;                           // per grid offset: R^2
  HyperbolaFit fit;
  double relative_rise = 0.0;  // (R^2 at the edges - R^2 at the centre) / centre
  std::string note;            // set when the offset is not pinned down
};

// The slice of camera var over [centre_s - half_width_s, centre_s +
// half_width_s], on those of point_ids that var covers across it; cams:
// the cameras whose planes join each point (the reference always).
// Preconditions (DLTSYNC_CHECK): var is not the reference; one mapping per
// camera. The new slice's rows take over the storage of `storage`'s (an
// earlier slice that is replaced), so that a search's successive slices
// reuse one block of memory.
Slice TabulateSlice(const SyncScene& scene, const std::vector<ClockMapping>& maps, const std::vector<int>& cams,
                    int var, double centre_s, double half_width_s, const std::vector<int>& point_ids,
                    Slice&& storage = {});

// The hyperbola around a minimum near centre_s; slice.note says why it does
// not pin the offset down, when it does not.
Slice FitSlice(const SyncScene& scene, const std::vector<ClockMapping>& maps, const std::vector<int>& cams, int var,
               double centre_s, const SyncOptions& options, const std::vector<int>& point_ids);

// Step 2 of the offset search: each of the first kMaxCandidates seeds
// (coarse_scan.h, lowest R first) refined by its hyperbola on the coarse
// points, at the seed's rate, and ranked by R measured at the refined
// offset; the best, and those whose R is within options.ambiguity_ratio of
// it, are the candidates, best first. The seeds are taken in the order of
// their offsets, in runs no longer than one sync window (options); before
// each run, attach_around(from, to, error) gives cam its splines around
// every mapping from the run's first to its last (a long recording is read
// in parts).
using AttachAround = std::function<bool(const ClockMapping& from, const ClockMapping& to, std::string* error)>;
bool RankCandidates(const SyncScene& scene, int cam, const std::vector<CoarseSeed>& seeds,
                    const std::vector<int>& coarse_ids, const SyncOptions& options, const AttachAround& attach_around,
                    std::vector<OffsetCandidate>* candidates, std::string* error);

}  // namespace dltsync
