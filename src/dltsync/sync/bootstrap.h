// The 95% intervals of the offsets and the rates by a two-way bootstrap:
// blocks of reference frames (keeping the correlation between nearby frames
// and between the markers of one frame) crossed with markers (keeping each
// marker's own systematic error, such as a keypoint that means different
// things in different views), both drawn with replacement. A replicate
// gives each reference point the multiplicity (times its block was drawn) x
// (times its marker was drawn). The offset's replicate is the vertex of its
// hyperbola fit (slice.h); the rates' and line times' is the joint
// refinement's optimum (joint_refinement.h) with each point's residuals
// counted that many times.
// They measure the digitising noise, not the calibration's error.
#pragma once

#include <array>
#include <random>
#include <vector>

#include "dltsync/sync/slice.h"

namespace dltsync {

// Draws replicates' multiplicities for the points point_ids of a scene.
class TwoWayResampler {
 public:
  TwoWayResampler(const SyncScene& scene, const std::vector<int>& point_ids, std::uint32_t seed);
  // One replicate: multiplicity[i] for point_ids[i].
  const std::vector<int>& Draw();

 private:
  std::vector<int> block_of_, marker_of_;  // per point
  int num_blocks_ = 1, num_markers_ = 1;
  std::mt19937 rng_;
  std::vector<int> block_weight_, marker_weight_, multiplicity_;
};

// ci = [2.5%, 97.5%] quantiles of the replicates' vertices, s; replicates
// with no vertex inside the window count at its edges. False when more than
// 2.5% of them had none. options.bootstrap_replicates == 0: [t0, t0].
bool BootstrapInterval(const SyncScene& scene, const Slice& slice, const SyncOptions& options, double ci[2]);

// The joint refinement's unknowns, each camera's [2.5%, 97.5%] quantiles
// over options.rate_bootstrap_replicates refinements started at maps (the
// optimum): its offset, rate and line time (the reference's fixed ones at
// their values). What is not free stays at its value. False (ci unset)
// when fewer than 97.5% of the refinements succeeded.
struct JointInterval {
  std::array<double, 2> offset_s, rate, line_time_s;
};
bool BootstrapJoint(const SyncScene& scene, const std::vector<ClockMapping>& maps, const SyncOptions& options,
                    std::vector<JointInterval>* ci);

}  // namespace dltsync
