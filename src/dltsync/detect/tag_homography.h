// The homography from a square tag's own plane to the image, from its four
// corners: H (x, y, 1)^T ~ (u, v, 1)^T, with the plane's corners
// (-1, 1), (1, 1), (1, -1), (-1, -1) going to corners[0..3], in pixels
// (libapriltag's order: corner 0 is the tag's bottom-left, x runs along its
// rows and y down them). Closed form (the projective map of the unit square
// onto a quadrilateral, Heckbert 1989), composed with
// (x, y) -> ((x + 1) / 2, (1 - y) / 2): no linear solve, in doubles; not
// finite for a degenerate quadrilateral (three corners on a line). For the
// re-measure's bit check and the plates' outlines (tag_remeasure.h,
// plate_overlap.h), each evaluated for every tag of every frame.
#pragma once

#include <Eigen/Dense>
#include <array>

namespace dltsync {

inline Eigen::Matrix3d TagToImage(const std::array<Eigen::Vector2d, 4>& corners) {
  // The unit square's (0, 0), (1, 0), (1, 1), (0, 1) to corners[0..3].
  const Eigen::Vector2d& p0 = corners[0];
  const Eigen::Vector2d& p1 = corners[1];
  const Eigen::Vector2d& p2 = corners[2];
  const Eigen::Vector2d& p3 = corners[3];
  const Eigen::Vector2d d1 = p1 - p2, d2 = p3 - p2, d3 = p0 - p1 + p2 - p3;
  const double det = d1.x() * d2.y() - d2.x() * d1.y();
  const double g = (d3.x() * d2.y() - d2.x() * d3.y()) / det;  // 0 for a parallelogram
  const double h = (d1.x() * d3.y() - d3.x() * d1.y()) / det;
  Eigen::Matrix3d square;
  square << p1.x() - p0.x() + g * p1.x(), p3.x() - p0.x() + h * p3.x(), p0.x(),  //
      p1.y() - p0.y() + g * p1.y(), p3.y() - p0.y() + h * p3.y(), p0.y(),        //
      g, h, 1.0;
  Eigen::Matrix3d plane_to_square;
  plane_to_square << 0.5, 0.0, 0.5, 0.0, -0.5, 0.5, 0.0, 0.0, 1.0;
  return square * plane_to_square;
}

// Where the tag-plane point (x, y) falls in the image under h.
inline Eigen::Vector2d MapPoint(const Eigen::Matrix3d& h, double x, double y) {
  const Eigen::Vector3d q = h * Eigen::Vector3d(x, y, 1.0);
  return q.head<2>() / q.z();
}

}  // namespace dltsync
