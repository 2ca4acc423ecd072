#include "dltsync/dlt/from_opencv_camera.h"

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace dltsync {
namespace {

// Observed positions on a grid over the whole image, corners included.
constexpr int kGridSide = 40;

struct Sample {
  Eigen::Vector2d observed, ideal;  // px
};

// The ideal normalised position that OpenCV's model distorts to `distorted`,
// by Newton's method from the distorted one (a numeric 2x2 Jacobian); false
// where it does not converge (past the radius where the model folds back).
bool UndistortNormalised(const OpenCvCamera& c, const Eigen::Vector2d& distorted, Eigen::Vector2d* ideal) {
  Eigen::Vector2d x = distorted;
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d r = c.Distort(x) - distorted;
    if (r.norm() < 1e-12) {
      *ideal = x;
      return true;
    }
    constexpr double h = 1e-7;
    Eigen::Matrix2d j;
    j.col(0) = (c.Distort(x + Eigen::Vector2d(h, 0)) - c.Distort(x - Eigen::Vector2d(h, 0))) / (2 * h);
    j.col(1) = (c.Distort(x + Eigen::Vector2d(0, h)) - c.Distort(x - Eigen::Vector2d(0, h))) / (2 * h);
    if (!(std::abs(j.determinant()) > 1e-9)) return false;
    x -= j.inverse() * r;
  }
  return false;
}

std::vector<Sample> DistortionSamples(const OpenCvCamera& c) {
  const Eigen::Matrix3d k_inv = c.camera_matrix.inverse();
  std::vector<Sample> samples;
  for (int i = 0; i < kGridSide; ++i)
    for (int j = 0; j < kGridSide; ++j) {
      const Eigen::Vector2d observed((c.width_px - 1) * i / (kGridSide - 1.0),
                                     (c.height_px - 1) * j / (kGridSide - 1.0));
      Eigen::Vector2d ideal_n;
      if (!UndistortNormalised(c, (k_inv * observed.homogeneous()).hnormalized(), &ideal_n)) continue;
      // A position the model reaches from a fold (radius past its maximum) is not one a lens images.
      if (ideal_n.norm() > 0 && (c.Distort(ideal_n * 1.001) - c.Distort(ideal_n)).dot(ideal_n) <= 0) continue;
      samples.push_back({observed, c.ToPixels(ideal_n)});
    }
  return samples;
}

// L12..L16 by least squares: du, dv (core/dlt_types.h) are linear in them.
void FitDistortion(const std::vector<Sample>& samples, Dlt* dlt) {
  const Eigen::Vector2d centre = dlt->PrincipalPoint();
  const int n = static_cast<int>(samples.size());
  Eigen::MatrixXd a(2 * n, 5);
  Eigen::VectorXd b(2 * n);
  for (int i = 0; i < n; ++i) {
    const double xi = samples[i].observed.x() - centre.x(), eta = samples[i].observed.y() - centre.y();
    const double r2 = xi * xi + eta * eta;
    a.row(2 * i) << xi * r2, xi * r2 * r2, xi * r2 * r2 * r2, r2 + 2 * xi * xi, 2 * xi * eta;
    a.row(2 * i + 1) << eta * r2, eta * r2 * r2, eta * r2 * r2 * r2, 2 * xi * eta, r2 + 2 * eta * eta;
    b.segment<2>(2 * i) = samples[i].ideal - samples[i].observed;
  }
  // The columns span r^2 to r^7 in pixels: scale them to unit norm first.
  const Eigen::VectorXd scale = a.colwise().norm().cwiseMax(1e-300).cwiseInverse().transpose();
  const Eigen::VectorXd d = scale.cwiseProduct((a * scale.asDiagonal()).colPivHouseholderQr().solve(b));
  dlt->distortion_terms = 5;
  for (int k = 0; k < 5; ++k) dlt->D[k] = d[k];
}

}  // namespace

Dlt DltFromOpenCvCamera(const OpenCvCamera& c, DistortionFitReport* fit) {
  Eigen::Matrix<double, 3, 4> rt;
  rt << c.cam_from_world_rotation, c.cam_from_world_translation;
  const Eigen::Matrix<double, 3, 4> p = c.camera_matrix * rt;
  Dlt dlt;
  for (int k = 0; k < 11; ++k) dlt.L[k] = p(k / 4, k % 4) / p(2, 3);
  *fit = DistortionFitReport();
  if (!c.has_distortion()) return dlt;
  const std::vector<Sample> samples = DistortionSamples(c);
  if (samples.size() < 10) return dlt;
  FitDistortion(samples, &dlt);
  double sum_sq = 0.0;
  for (const Sample& s : samples) {
    const double e = (dlt.Undistort(s.observed) - s.ideal).norm();
    sum_sq += e * e;
    fit->max_px = std::max(fit->max_px, e);
  }
  fit->samples = static_cast<int>(samples.size());
  fit->rms_px = std::sqrt(sum_sq / samples.size());
  return dlt;
}

}  // namespace dltsync
