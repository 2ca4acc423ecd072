// The 11-parameter Direct Linear Transformation of one camera.
//
//   u = (L1 x + L2 y + L3 z + L4) / (L9 x + L10 y + L11 z + 1)
//   v = (L5 x + L6 y + L7 z + L8) / (L9 x + L10 y + L11 z + 1)
//
// (x, y, z) in object units (metres in the files we ship), (u, v) in pixels,
// u right, v down, (0, 0) the centre of the top-left pixel (interface.md).
// Abdel-Aziz & Karara (1971). L is stored 0-based: L[0] is L1.
#pragma once

#include <Eigen/Core>
#include <array>

namespace dltsync {

struct Dlt {
  std::array<double, 11> L{};

  // The image position of point_in_world. Precondition: the point is not on
  // the camera's principal plane (the denominator is not zero).
  Eigen::Vector2d Project(const Eigen::Vector3d& point_in_world) const {
    const double w = L[8] * point_in_world.x() + L[9] * point_in_world.y() + L[10] * point_in_world.z() + 1.0;
    return {(L[0] * point_in_world.x() + L[1] * point_in_world.y() + L[2] * point_in_world.z() + L[3]) / w,
            (L[4] * point_in_world.x() + L[5] * point_in_world.y() + L[6] * point_in_world.z() + L[7]) / w};
  }

  // The 3x4 projection matrix P with P(2,3) = 1, so that [u v 1] ~ P [x y z 1].
  Eigen::Matrix<double, 3, 4> Matrix() const {
    Eigen::Matrix<double, 3, 4> p;
    p << L[0], L[1], L[2], L[3], L[4], L[5], L[6], L[7], L[8], L[9], L[10], 1.0;
    return p;
  }
};

}  // namespace dltsync
