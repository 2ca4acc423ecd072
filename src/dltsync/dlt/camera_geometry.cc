#include "dltsync/dlt/camera_geometry.h"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

namespace dltsync {

std::optional<Eigen::Vector3d> CameraCentre(const Dlt& dlt) {
  const Eigen::Matrix<double, 3, 4> p = dlt.Matrix();
  const Eigen::Matrix3d m = p.leftCols<3>();
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(m);
  if (!lu.isInvertible()) return std::nullopt;
  return Eigen::Vector3d(-lu.solve(p.col(3)));
}

Eigen::Vector3d PrincipalAxis(const Dlt& dlt) {
  const Eigen::Matrix3d m = dlt.Matrix().leftCols<3>();
  const Eigen::Vector3d axis = m.row(2).transpose().normalized();
  return m.determinant() < 0.0 ? Eigen::Vector3d(-axis) : axis;
}

double TriangulationAngleDeg(const Eigen::Vector3d& centre_a, const Eigen::Vector3d& centre_b,
                             const Eigen::Vector3d& at) {
  const Eigen::Vector3d a = centre_a - at, b = centre_b - at;
  if (a.norm() == 0.0 || b.norm() == 0.0 || (centre_a - centre_b).norm() == 0.0) return 0.0;
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

std::optional<Eigen::Vector3d> WhereTheCamerasLook(const std::vector<Dlt>& dlts) {
  // Sum over cameras of (I - a a^T) (x - C) = 0.
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const Dlt& dlt : dlts) {
    const std::optional<Eigen::Vector3d> c = CameraCentre(dlt);
    if (!c) return std::nullopt;
    const Eigen::Vector3d axis = PrincipalAxis(dlt);
    const Eigen::Matrix3d across = Eigen::Matrix3d::Identity() - axis * axis.transpose();
    a += across;
    b += across * *c;
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  // Parallel axes leave one direction (along them) unconstrained.
  if (!(s(2) > 1e-3 * s(0))) return std::nullopt;
  return Eigen::Vector3d(svd.solve(b));
}

bool CheckTriangulation(const std::vector<Dlt>& dlts, const std::vector<std::string>& names,
                        const std::optional<Eigen::Vector3d>& scene, std::string* why) {
  std::vector<Eigen::Vector3d> centres;
  for (size_t c = 0; c < dlts.size(); ++c) {
    const std::optional<Eigen::Vector3d> centre = CameraCentre(dlts[c]);
    if (!centre) {
      *why = names[c] + ": its DLT is not a camera (its 3x3 part is singular): the calibration failed";
      return false;
    }
    centres.push_back(*centre);
  }
  for (size_t a = 0; a < dlts.size(); ++a)
    for (size_t b = a + 1; b < dlts.size(); ++b) {
      const double baseline = (centres[a] - centres[b]).norm();
      const double scale = std::max(centres[a].norm(), centres[b].norm());
      const bool coincide = baseline <= 1e-9 * std::max(1.0, scale);
      const double angle = coincide ? 0.0 : scene ? TriangulationAngleDeg(centres[a], centres[b], *scene) : 90.0;
      if (!coincide && angle >= kMinTriangulationAngleDeg) continue;
      char text[320];
      std::snprintf(text, sizeof text,
                    "%s and %s see the scene from %s: their DLTs put them %.3g object units apart, %.2g degrees "
                    "apart as seen from the scene (need %.0g); they cannot triangulate%s",
                    names[a].c_str(), names[b].c_str(), coincide ? "the same place" : "nearly the same place", baseline,
                    angle, kMinTriangulationAngleDeg,
                    coincide ? " (the same video given twice, or the same DLT for both?)" : "");
      *why = text;
      return false;
    }
  return true;
}

}  // namespace dltsync
