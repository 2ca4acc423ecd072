#include "dltsync/dlt/reconstruct.h"

#include <Eigen/Dense>
#include <cmath>

namespace dltsync {

void ObservationPlanes(const CameraObservation& o, Eigen::Matrix<double, 2, 3>* normals,
                       Eigen::Vector2d* offsets) {
  const auto& L = o.dlt->L;
  (*normals) << L[0] - L[8] * o.u_px, L[1] - L[9] * o.u_px, L[2] - L[10] * o.u_px,  //
      L[4] - L[8] * o.v_px, L[5] - L[9] * o.v_px, L[6] - L[10] * o.v_px;
  (*offsets) << o.u_px - L[3], o.v_px - L[7];
  for (int r = 0; r < 2; ++r) {
    const double norm = normals->row(r).norm();
    normals->row(r) /= norm;
    (*offsets)(r) /= norm;
  }
}

bool ReconstructPointFast(std::span<const CameraObservation> observations, Eigen::Vector3d* point,
                          double* sum_sq_distance) {
  if (observations.size() < 2) return false;
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 2, 3> n;
  Eigen::Vector2d d;
  for (const CameraObservation& o : observations) {
    ObservationPlanes(o, &n, &d);
    ata.noalias() += n.transpose() * n;
    atb.noalias() += n.transpose() * d;
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
  // Unit normals make trace(ata) = number of planes; a tiny pivot means the
  // planes meet in a line, not a point.
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
      ldlt.vectorD().minCoeff() < 1e-12 * ata.trace())
    return false;
  *point = ldlt.solve(atb);
  // The residuals are summed explicitly: b'b - x'A'b would cancel
  // catastrophically when the point fits its planes to a micrometre.
  double sum_sq = 0.0;
  for (const CameraObservation& o : observations) {
    ObservationPlanes(o, &n, &d);
    sum_sq += (n * *point - d).squaredNorm();
  }
  *sum_sq_distance = sum_sq;
  return true;
}

PointReconstruction ReconstructPoint(std::span<const CameraObservation> observations) {
  PointReconstruction result;
  double sum_sq = 0.0;
  if (!ReconstructPointFast(observations, &result.point_in_world, &sum_sq)) return result;
  Eigen::Matrix<double, 2, 3> n;
  Eigen::Vector2d d;
  sum_sq = 0.0;
  for (const CameraObservation& o : observations) {
    ObservationPlanes(o, &n, &d);
    const Eigen::Vector2d r = n * result.point_in_world - d;
    result.plane_distances.push_back(r(0));
    result.plane_distances.push_back(r(1));
    sum_sq += r.squaredNorm();
  }
  result.rms_distance = std::sqrt(sum_sq / result.plane_distances.size());
  result.ok = true;
  return result;
}

}  // namespace dltsync
