#include "dltsync/dlt/reconstruct.h"

#include <Eigen/Dense>
#include <cmath>

namespace dltsync {

PlanePair ObservationPlanes(const Dlt& dlt, double observed_u, double observed_v, double weight) {
  // The planes pass through the ideal (undistorted) image position.
  const Eigen::Vector2d ideal = dlt.Undistort({observed_u, observed_v});
  const double u = ideal.x(), v = ideal.y();
  const auto& L = dlt.L;
  PlanePair p;
  p.weight = weight;
  p.normals << L[0] - L[8] * u, L[1] - L[9] * u, L[2] - L[10] * u,  //
      L[4] - L[8] * v, L[5] - L[9] * v, L[6] - L[10] * v;
  p.offsets << u - L[3], v - L[7];
  for (int r = 0; r < 2; ++r) {
    const double norm = p.normals.row(r).norm();
    p.normals.row(r) /= norm;
    p.offsets(r) /= norm;
  }
  return p;
}

PlanePair ObservationPlanes(const CameraObservation& o) { return ObservationPlanes(*o.dlt, o.u_px, o.v_px, o.weight); }

bool SolvePlanes(std::span<const PlanePair> planes, Eigen::Vector3d* point, double* sum_sq_distance) {
  if (planes.size() < 2) return false;
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (const PlanePair& p : planes) {
    ata.noalias() += p.weight * p.normals.transpose() * p.normals;
    atb.noalias() += p.weight * p.normals.transpose() * p.offsets;
  }
  // Closed-form inverse of the symmetric 3x3 normal matrix. Unit normals make
  // trace(ata) the planes' total weight; a determinant tiny against trace^3
  // means the planes meet in a line, not a point.
  const double c00 = ata(1, 1) * ata(2, 2) - ata(1, 2) * ata(1, 2);
  const double c01 = ata(0, 2) * ata(1, 2) - ata(0, 1) * ata(2, 2);
  const double c02 = ata(0, 1) * ata(1, 2) - ata(0, 2) * ata(1, 1);
  const double det = ata(0, 0) * c00 + ata(0, 1) * c01 + ata(0, 2) * c02;
  const double trace = ata.trace();
  if (!(det > 1e-12 * trace * trace * trace)) return false;
  const double c11 = ata(0, 0) * ata(2, 2) - ata(0, 2) * ata(0, 2);
  const double c12 = ata(0, 1) * ata(0, 2) - ata(0, 0) * ata(1, 2);
  const double c22 = ata(0, 0) * ata(1, 1) - ata(0, 1) * ata(0, 1);
  *point = Eigen::Vector3d(c00 * atb(0) + c01 * atb(1) + c02 * atb(2), c01 * atb(0) + c11 * atb(1) + c12 * atb(2),
                           c02 * atb(0) + c12 * atb(1) + c22 * atb(2)) /
           det;
  // Summed explicitly: b'b - x'A'b would cancel catastrophically when the
  // point fits its planes to a micrometre.
  double sum_sq = 0.0;
  for (const PlanePair& p : planes) sum_sq += p.weight * (p.normals * *point - p.offsets).squaredNorm();
  *sum_sq_distance = sum_sq;
  return true;
}

bool ReconstructPointFast(std::span<const CameraObservation> observations, Eigen::Vector3d* point,
                          double* sum_sq_distance) {
  constexpr size_t kMaxCameras = 64;
  if (observations.size() > kMaxCameras) return false;
  PlanePair planes[kMaxCameras];
  for (size_t i = 0; i < observations.size(); ++i) planes[i] = ObservationPlanes(observations[i]);
  return SolvePlanes(std::span<const PlanePair>(planes, observations.size()), point, sum_sq_distance);
}

PointReconstruction ReconstructPoint(std::span<const CameraObservation> observations) {
  PointReconstruction result;
  double sum_sq = 0.0;
  if (!ReconstructPointFast(observations, &result.point_in_world, &sum_sq)) return result;
  double total_weight = 0.0;
  for (const CameraObservation& o : observations) {
    const PlanePair p = ObservationPlanes(o);
    const Eigen::Vector2d r = p.normals * result.point_in_world - p.offsets;
    result.plane_distances.push_back(r(0));
    result.plane_distances.push_back(r(1));
    total_weight += o.weight;
  }
  result.rms_distance = std::sqrt(sum_sq / (2.0 * total_weight));
  result.ok = true;
  return result;
}

}  // namespace dltsync
