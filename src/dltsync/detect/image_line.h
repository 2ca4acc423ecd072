// A straight line in the image, p(s) = point + s direction (pixels), and
// where two of them cross: the square refinements' edges and diagonals
// (edge_refine.h, tag_remeasure.h).
#pragma once

#include <Eigen/Dense>

namespace dltsync {

struct ImageLine {
  Eigen::Vector2d point, direction;
};

// The crossing of a and b (not finite when they are parallel).
inline Eigen::Vector2d Intersect(const ImageLine& a, const ImageLine& b) {
  Eigen::Matrix2d m;
  m << a.direction, -b.direction;
  const Eigen::Vector2d st = m.partialPivLu().solve(b.point - a.point);
  return a.point + st[0] * a.direction;
}

}  // namespace dltsync
