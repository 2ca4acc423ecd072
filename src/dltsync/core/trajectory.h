// Reconstructed 3D marker positions (interface.md, points3d.csv):
// time_s on the reference clock, position in object units, and r, the RMS
// distance of the point from its planes (eq. 4 of the method).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <string>
#include <vector>

namespace dltsync {

struct TrajectorySample {
  double time_s = 0.0;
  std::string marker;
  Eigen::Vector3d point_in_world = Eigen::Vector3d::Zero();
  double rms_distance = 0.0;
  int cameras = 0;      // how many cameras saw it
  bool filled = false;  // interpolated across a gap, not reconstructed (rms_distance is then NaN)
};

// Pointers to the samples in (time, marker) order (the order in which
// ReconstructTrajectories gives them; sorted here if they are not): 8 bytes
// a sample, for writers that go through them frame by frame.
inline std::vector<const TrajectorySample*> InTimeOrder(const std::vector<TrajectorySample>& samples) {
  std::vector<const TrajectorySample*> order;
  order.reserve(samples.size());
  for (const TrajectorySample& s : samples) order.push_back(&s);
  const auto before = [](const TrajectorySample* a, const TrajectorySample* b) {
    return a->time_s != b->time_s ? a->time_s < b->time_s : a->marker < b->marker;
  };
  if (!std::is_sorted(order.begin(), order.end(), before)) std::stable_sort(order.begin(), order.end(), before);
  return order;
}

}  // namespace dltsync
