// The Cramer-Rao lower bound on the camera offsets: the smallest standard
// deviation any unbiased estimator of the offsets can reach, given the pixel
// noise, the true cameras and the true motion.
//
// Model (the one the method itself assumes, linearised at the truth): each
// marker m's 3D position X_m,k at every reference-camera instant t_k where
// the reference camera sees it is an unknown (nuisance) parameter; between
// them the position is the local cubic (4-point Lagrange) interpolation
//     X_m(t) = sum_k w_k(t) X_m,k.
// The reference camera observes u = P_ref(X_m,k) + e; camera c observes
// u = P_c(X_m(t + delta_c)) + e at its own instants t (on the reference
// clock), with e ~ N(0, sigma_c^2) per coordinate. The Fisher information of
// theta = (delta, X) is J^T J with J the noise-whitened Jacobian
// (d u / d delta_c = dP_c/dX * dX_m/dt, d u / d X_m,k = w_k dP_c/dX), and
// the bound is sqrt([F^-1]_cc) of the offsets' block of its inverse, i.e.
// of the Schur complement F_dd - F_dX F_XX^-1 F_Xd summed over markers
// (markers share no nuisance parameters). Rates are taken as known.
//
// The calibration free (BoundUnknowns::calibration): every camera's DLT
// parameters theta_c (its parameter_count(), the reference's too) are
// unknowns as well. They are informed by the moving markers' observations
// (d u / d theta_c, the same rows as the offsets') and by the control
// points: camera c sees control point j, at the exactly known position Y_j,
// at u = P_c(Y_j; theta_c) + e with e ~ N(0, s_c^2) per coordinate, s_c the
// error of a control point's image position (a median over frames: what is
// left is its frozen bias, taken here as a draw of that noise). The DLTs are
// then eliminated like the positions: F_tt - F_ttheta F_thetatheta^-1
// F_thetat. The gauge: free DLTs and free positions leave a projective
// transformation of the world (15 degrees of freedom) undetermined; the
// control points' known coordinates fix it, so each camera needs at least 6
// control points that are not coplanar. This is the bound of the joint
// problem (bundle adjustment), below that of a calibration from the control
// points alone followed by a search with those DLTs fixed.
// Units: seconds, pixels, object units. Preconditions: dlts[c] are the
// true cameras; times are true instants on the reference clock.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "dltsync/core/dlt_types.h"

namespace dltsync {

// One marker's truth.
struct BoundTrack {
  // The reference camera's instants at which it sees the marker (increasing)
  // and the marker's true position at each.
  std::vector<double> ref_times_s;
  std::vector<Eigen::Vector3d> positions;
  // seen_at_s[c]: the true reference-clock instants at which camera c sees
  // the marker (the reference camera's own entry is ignored).
  std::vector<std::vector<double>> seen_at_s;
};

struct OffsetBound {
  // False when the motion does not pin every offset down (singular Fisher
  // information): the bound is then infinite.
  bool determined = false;
  std::vector<double> offset_sd_s;  // per camera; 0 for the reference
  // Per camera, the bound on its line time where it is free
  // (BoundUnknowns::line_time_free), s a row; 0 where it is known; empty
  // when not determined.
  std::vector<double> line_time_sd_s;
};

// The calibration as unknowns (header): per camera, the control points it
// was calibrated from and the noise of their image positions.
struct BoundCalibration {
  std::vector<std::vector<Eigen::Vector3d>> control_points;  // [camera], object units
  std::vector<double> control_sigma_px;                      // [camera], per coordinate
};

// What is unknown besides the offsets and the positions.
struct BoundUnknowns {
  // line_time_free[c] (empty: none): camera c's rolling-shutter line time l_c
  // is unknown: its observation at row v then moves with it as with an
  // offset of l_c v, d u / d l_c = v d u / d delta_c; for the reference, whose
  // observations are the positions at its frame instants, d u / d l_ref =
  // v J x'(t) (the position l_ref v after the instant). Its information is
  // eliminated with the positions'.
  std::vector<bool> line_time_free;
  // Set: every camera's DLT (header). The bound is then undetermined when
  // some camera's control points do not fix its DLT.
  std::optional<BoundCalibration> calibration;
};

// sigma_px[c]: camera c's pixel noise on the moving markers, per coordinate.
OffsetBound OffsetCramerRaoBound(const std::vector<Dlt>& dlts, const std::vector<double>& sigma_px, int reference,
                                 const std::vector<BoundTrack>& tracks, const BoundUnknowns& unknowns = {});

}  // namespace dltsync
