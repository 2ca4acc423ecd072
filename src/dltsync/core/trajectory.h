// Reconstructed 3D marker positions (interface.md, points3d.csv):
// time_s on the reference clock, position in object units, and r, the RMS
// distance of the point from its planes (eq. 4 of the method).
#pragma once

#include <Eigen/Core>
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

}  // namespace dltsync
