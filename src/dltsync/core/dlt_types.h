// The Direct Linear Transformation of one camera: 11 parameters, and the 12-
// and 16-parameter forms that also correct image distortion.
//
// The 11-parameter DLT (Abdel-Aziz & Karara 1971) maps a point (x, y, z) in
// object units (metres in the files we ship) to the ideal image position
//   u* = (L1 x + L2 y + L3 z + L4) / (L9 x + L10 y + L11 z + 1)
//   v* = (L5 x + L6 y + L7 z + L8) / (L9 x + L10 y + L11 z + 1)
// in pixels, u right, v down, (0, 0) the centre of the top-left pixel
// (interface.md).
//
// Distortion, as in the 16-parameter DLT of the literature (Walton 1981,
// Hatze 1988; Kwon3D's "DLT method"), is a correction added to the OBSERVED
// image position (u, v) to give the ideal one:
//   u* = u + du,  v* = v + dv,  with  xi = u - u0,  eta = v - v0,
//   r^2 = xi^2 + eta^2,  K = L12 r^2 + L13 r^4 + L14 r^6,
//   du = xi K  + L15 (r^2 + 2 xi^2) + 2 L16 xi eta
//   dv = eta K + 2 L15 xi eta + L16 (r^2 + 2 eta^2)
// L12..L14 are radial terms (units px^-2, px^-4, px^-6), L15 and L16 Brown's
// decentering terms (px^-1; Brown 1966, with his factor 2 on the cross term,
// which some statements of the 16-parameter DLT drop). The distortion centre
// (u0, v0) is the principal point of L1..L11, as in that literature:
//   u0 = (L1 L9 + L2 L10 + L3 L11) / (L9^2 + L10^2 + L11^2)
//   v0 = (L5 L9 + L6 L10 + L7 L11) / (L9^2 + L10^2 + L11^2)
// so it is not a separate unknown. The 12-parameter DLT has L12 only; the
// 16-parameter one all five. Because the correction acts on observed
// positions, undistorting is explicit; projecting into the observed image
// inverts it by Newton's method.
//
// Storage is 0-based: L[0] is L1; D[0] is L12 ... D[4] is L16.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

namespace dltsync {

// The correction (du, dv) at the observed position (u, v), and, when jacobian
// is given, d(du, dv)/d(u, v) row-major. T is double or a Ceres Jet.
template <typename T>
void DltDistortionCorrection(const T* L, const T* D, int terms, const T& u, const T& v, T* du, T* dv,
                             T* jacobian = nullptr) {
  const T n2 = L[8] * L[8] + L[9] * L[9] + L[10] * L[10];
  const T u0 = (L[0] * L[8] + L[1] * L[9] + L[2] * L[10]) / n2;
  const T v0 = (L[4] * L[8] + L[5] * L[9] + L[6] * L[10]) / n2;
  const T xi = u - u0, eta = v - v0;
  const T r2 = xi * xi + eta * eta;
  T k = D[0] * r2, dk_dr2 = D[0];  // K and dK/d(r^2)
  T p1 = T(0.0), p2 = T(0.0);
  if (terms >= 5) {
    k += (D[1] + D[2] * r2) * r2 * r2;
    dk_dr2 += (T(2.0) * D[1] + T(3.0) * D[2] * r2) * r2;
    p1 = D[3];
    p2 = D[4];
  }
  *du = xi * k + p1 * (r2 + T(2.0) * xi * xi) + T(2.0) * p2 * xi * eta;
  *dv = eta * k + T(2.0) * p1 * xi * eta + p2 * (r2 + T(2.0) * eta * eta);
  if (jacobian) {
    jacobian[0] = k + T(2.0) * xi * xi * dk_dr2 + T(6.0) * p1 * xi + T(2.0) * p2 * eta;
    jacobian[1] = T(2.0) * xi * eta * dk_dr2 + T(2.0) * p1 * eta + T(2.0) * p2 * xi;
    jacobian[2] = T(2.0) * xi * eta * dk_dr2 + T(2.0) * p1 * eta + T(2.0) * p2 * xi;
    jacobian[3] = k + T(2.0) * eta * eta * dk_dr2 + T(2.0) * p1 * xi + T(6.0) * p2 * eta;
  }
}

// The observed position (u, v) whose corrected position is the ideal
// (u*, v*): Newton's method on (u, v) + correction(u, v) = (u*, v*) from
// a start on the branch nearest the distortion centre, each step halved
// until it reduces the mismatch. Returns false when the mismatch does not
// fall below 1e-9 px: (u*, v*) lies where the correction is not invertible
// (far outside the calibrated part of the image); (u, v) is then the best
// position found.
inline bool DltDistort(const double* L, const double* D, int terms, double u_ideal, double v_ideal, double* u,
                       double* v) {
  const auto mismatch = [&](double uu, double vv, double* fu, double* fv, double* j) {
    double du, dv;
    DltDistortionCorrection(L, D, terms, uu, vv, &du, &dv, j);
    *fu = uu + du - u_ideal;
    *fv = vv + dv - v_ideal;
    return *fu * *fu + *fv * *fv;
  };
  // Start on the branch nearest the distortion centre: march out along the
  // ray from the centre through (u*, v*) to where the corrected point first
  // reaches (u*, v*)'s distance. A fitted polynomial turns over outside the
  // calibrated part of the image, which gives (u*, v*) a second, spurious
  // preimage further out; Newton from (u*, v*) itself can land on it.
  const double n2 = L[8] * L[8] + L[9] * L[9] + L[10] * L[10];
  const double u0 = (L[0] * L[8] + L[1] * L[9] + L[2] * L[10]) / n2;
  const double v0 = (L[4] * L[8] + L[5] * L[9] + L[6] * L[10]) / n2;
  const double ray_u = u_ideal - u0, ray_v = v_ideal - v0, ray2 = ray_u * ray_u + ray_v * ray_v;
  double fu, fv, j[4];
  *u = u_ideal;
  *v = v_ideal;
  if (ray2 > 0.0) {
    // reach(s): how far along the ray, as a fraction of (u*, v*)'s distance,
    // the point at fraction s lands once corrected.
    const auto reach = [&](double s) {
      double du, dv;
      DltDistortionCorrection(L, D, terms, u0 + s * ray_u, v0 + s * ray_v, &du, &dv);
      return ((s * ray_u + du) * ray_u + (s * ray_v + dv) * ray_v) / ray2;
    };
    double previous_s = 0.0, previous_reach = 0.0;
    bool bracketed = false;
    for (double s = 0.05; s <= 4.0 && !bracketed; s += 0.05) {
      const double r = reach(s);
      if (r >= 1.0) {
        const double t = previous_s + (s - previous_s) * (1.0 - previous_reach) / (r - previous_reach);
        *u = u0 + t * ray_u;
        *v = v0 + t * ray_v;
        bracketed = true;
      }
      previous_s = s;
      previous_reach = r;
    }
    if (!bracketed) return false;
  }
  double f2 = mismatch(*u, *v, &fu, &fv, j);
  for (int iteration = 0; iteration < 100 && f2 > 1e-18; ++iteration) {
    const double a = 1.0 + j[0], b = j[1], c = j[2], d = 1.0 + j[3];
    const double det = a * d - b * c;
    if (det == 0.0) return false;
    const double step_u = -(d * fu - b * fv) / det, step_v = -(a * fv - c * fu) / det;
    bool reduced = false;
    for (double t = 1.0; t > 1e-6 && !reduced; t *= 0.5) {
      double gu, gv, k[4];
      const double g2 = mismatch(*u + t * step_u, *v + t * step_v, &gu, &gv, k);
      if (g2 < f2) {
        *u += t * step_u, *v += t * step_v;
        fu = gu, fv = gv, f2 = g2;
        std::copy(k, k + 4, j);
        reduced = true;
      }
    }
    if (!reduced) break;
  }
  // On the centre's branch the map is orientation-preserving.
  return f2 <= 1e-18 && (1.0 + j[0]) * (1.0 + j[3]) - j[1] * j[2] > 0.0;
}

struct Dlt {
  std::array<double, 11> L{};
  // The distortion terms L12..L16; distortion_terms of them are in use:
  // 0 (the 11-parameter DLT), 1 (12 parameters) or 5 (16 parameters).
  int distortion_terms = 0;
  std::array<double, 5> D{};

  int parameter_count() const { return 11 + distortion_terms; }

  // The ideal image position (u*, v*) of point_in_world: where an
  // undistorted camera would see it. Precondition: the point is not on the
  // camera's principal plane (the denominator is not zero).
  Eigen::Vector2d ProjectIdeal(const Eigen::Vector3d& point_in_world) const {
    const double w = L[8] * point_in_world.x() + L[9] * point_in_world.y() + L[10] * point_in_world.z() + 1.0;
    return {(L[0] * point_in_world.x() + L[1] * point_in_world.y() + L[2] * point_in_world.z() + L[3]) / w,
            (L[4] * point_in_world.x() + L[5] * point_in_world.y() + L[6] * point_in_world.z() + L[7]) / w};
  }

  // Where the camera sees point_in_world: the ideal position, distorted.
  Eigen::Vector2d Project(const Eigen::Vector3d& point_in_world) const {
    const Eigen::Vector2d ideal = ProjectIdeal(point_in_world);
    if (distortion_terms == 0) return ideal;
    Eigen::Vector2d observed;
    DltDistort(L.data(), D.data(), distortion_terms, ideal.x(), ideal.y(), &observed.x(), &observed.y());
    return observed;
  }

  // The ideal position of an observed image position (u*, v* above).
  Eigen::Vector2d Undistort(const Eigen::Vector2d& observed_px) const {
    Eigen::Vector2d ideal;
    Undistort(observed_px.x(), observed_px.y(), &ideal.x(), &ideal.y());
    return ideal;
  }
  // The same for T a double or a Ceres Jet.
  template <typename T>
  void Undistort(const T& u, const T& v, T* u_ideal, T* v_ideal) const {
    *u_ideal = u;
    *v_ideal = v;
    if (distortion_terms == 0) return;
    T l[11], d[5], du, dv;
    for (int k = 0; k < 11; ++k) l[k] = T(L[k]);
    for (int k = 0; k < 5; ++k) d[k] = T(D[k]);
    DltDistortionCorrection(l, d, distortion_terms, u, v, &du, &dv);
    *u_ideal += du;
    *v_ideal += dv;
  }

  // The principal point (u0, v0) of L1..L11, px: the distortion centre.
  Eigen::Vector2d PrincipalPoint() const {
    const double n2 = L[8] * L[8] + L[9] * L[9] + L[10] * L[10];
    return {(L[0] * L[8] + L[1] * L[9] + L[2] * L[10]) / n2, (L[4] * L[8] + L[5] * L[9] + L[6] * L[10]) / n2};
  }

  // The 3x4 projection matrix P with P(2,3) = 1, so that [u* v* 1] ~ P [x y z 1].
  Eigen::Matrix<double, 3, 4> Matrix() const {
    Eigen::Matrix<double, 3, 4> p;
    p << L[0], L[1], L[2], L[3], L[4], L[5], L[6], L[7], L[8], L[9], L[10], 1.0;
    return p;
  }
};

}  // namespace dltsync
