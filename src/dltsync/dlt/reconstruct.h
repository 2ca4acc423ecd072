// 3D reconstruction of one point from its image positions in 2 or more
// calibrated cameras, by the method's normalised planes (Yeadon & King).
//
// Each camera gives 2 planes a x + b y + c z = d:
//   (L1 - L9 u) x + (L2 - L10 u) y + (L3 - L11 u) z = u - L4   (and v with L5..L8)
// with (u, v) the ideal image position (the observed one corrected for the
// DLT's distortion terms, when it has them: dlt_types.h),
// each divided by sqrt(a^2 + b^2 + c^2), so that its residual is the point's
// distance from the plane in object units. The point solves the planes by
// least squares; r_i are its plane distances and r = sqrt(mean r_i^2) its RMS
// distance (eq. 4). Over many points, R = sqrt(mean r^2) (eq. 5).
// Weighted observations (a keypoint's likelihood, DigitisedRow::weight): a
// camera's two planes count w_i times, in the solve and in the mean,
//   minimise sum_i w_i |r_i|^2,   r^2 = sum_i w_i |r_i|^2 / (2 sum_i w_i),
// which is the unweighted method when every w_i is 1.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "dltsync/core/dlt_types.h"

namespace dltsync {

struct CameraObservation {
  const Dlt* dlt = nullptr;
  double u_px = 0.0;
  double v_px = 0.0;
  double weight = 1.0;
};

struct PointReconstruction {
  bool ok = false;  // false: < 2 cameras or parallel planes
  Eigen::Vector3d point_in_world = Eigen::Vector3d::Zero();
  std::vector<double> plane_distances;  // r_i, 2 per camera (u then v), object units
  double rms_distance = 0.0;            // r, eq. 4 (weighted)
};

PointReconstruction ReconstructPoint(std::span<const CameraObservation> observations);

// The same solve without allocation: the point and the weighted sum of
// squared plane distances, sum_i w_i |r_i|^2. Returns false for < 2
// cameras, more than 64, or a singular system.
bool ReconstructPointFast(std::span<const CameraObservation> observations, Eigen::Vector3d* point_in_world,
                          double* sum_sq_distance);

// The 2 normalised planes of one observation at its observed (distorted)
// image position: rows [a b c] of unit length,
// and d, so that the distance of x from plane r is normals.row(r) x - d(r).
struct PlanePair {
  Eigen::Matrix<double, 2, 3> normals;
  Eigen::Vector2d offsets;
  double weight = 1.0;  // the observation's
};
PlanePair ObservationPlanes(const CameraObservation& observation);
PlanePair ObservationPlanes(const Dlt& dlt, double u_px, double v_px, double weight = 1.0);

// The weighted least-squares point of a set of plane pairs and its sum of
// squared plane distances, each pair's times its weight. Returns false for
// < 2 pairs or planes meeting in a line.
bool SolvePlanes(std::span<const PlanePair> planes, Eigen::Vector3d* point_in_world, double* sum_sq_distance);

}  // namespace dltsync
