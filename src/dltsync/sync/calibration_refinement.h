// Every camera's DLT refined jointly with the timing (bundle adjustment),
// from the answer of the offset search.
//
// Unknowns: each camera's DLT (L1..L11 and its distortion terms, 11, 12 or
// 16 parameters, dlt_types.h), every non-reference camera's offset (and
// rate, with SyncOptions::free_rate), the 3D position of every moving
// marker at every reference frame and of every control point. Residuals,
// all in the ideal (undistorted) image, px, whitened by their noise:
//   control point j in camera c:   (P_c(X_j) - U_c(u_cj, v_cj)) / sigma_control
//   moving marker at reference time t in the reference camera:
//                                  (P_ref(X) - U_ref(s_ref(t))) / sigma_moving
//   ... and in camera c:           (P_c(X) - U_c(s_c((t - offset_c) / rate_c))) / sigma_moving
//   control point j's survey:      (X_j - X_j,surveyed) / survey_sigma
// with P_c the DLT's ideal projection, U_c its undistortion and s_c the
// camera's quintic spline of the marker (the sub-frame interpolation the
// offset search uses). A soft L1 loss (a smooth Huber) at 3 sigma on the
// image residuals.
// The two kinds of image position have their own noise: the control
// points', from the given calibration's residuals (calibration_interval.h),
// and the moving markers', their detections' about their splines (each
// run's residuals over its degrees of freedom). The splines' values are
// smoothed, so their residuals here are smaller (0.022 px for detections at
// 0.049 on analytic motion) but correlated over the smoothing's reach:
// weighted by their own residuals they counted for about 4 times what the
// detections hold, and the covariance below was that much too small
// (calibration_test.cc, CalibrationShare).
//
// Gauge: the surveyed control points fix the world frame, its scale and the
// projective ambiguity that image points alone leave (at least 6 of them,
// not coplanar, seen by every camera, as the linear calibration already
// needs); the reference's mapping is held at (0, 1), which fixes the time
// origin and scale; L12 of the 3x4 projection matrix is 1 (dlt_types.h),
// which fixes each DLT's scale. The moving markers' and control points'
// positions are eliminated by the Schur complement.
//
// Without control points (DLTs given alone), the given DLTs are the prior
// that holds the frame: anchors, 100 of the moving markers' reference points
// spread through the recording, triangulated at the answer found and held
// there, stand in for the control points, with each camera's image of them
// through its given DLT as their observation, weighted by
// SyncOptions::dlt_prior_px instead of sigma_control, and no survey term:
//   anchor k in camera c:          (P_c(X_k) - U_c(P_given,c(X_k))) / dlt_prior_px
// The moving markers then fix what the image points can (the cameras'
// relative geometry, the timing) and the anchors the rest (the projective
// frame). On analytic pairs calibrated from control points at 0.5 px
// (calibration_test.cc), the offsets' RMS error fell from 0.13 ms to
// 0.007, as with the control points themselves; priors of 0.3, 1 and 3 px
// gave offsets within 4 us of each other. But on rendered trials whose
// calibration is already good it pulls the offsets away (the smoke
// evaluation's mean error 16 -> 54 us), and from the true DLTs too (giant
// circles +7 -> +88 us): there the moving markers' own errors, not the
// calibration's, move it, the more so the looser the prior.
//
// The refinement is kept only when it converges and does not raise the
// held-out error beyond its noise; otherwise the reason
// is recorded and the given DLTs stand. Held out: 2 folds of the points,
// each reconstructed from DLTs calibrated and refined without it; for every
// held-out point j, d_j = e_refined,j^2 - e_calibrated,j^2, and the
// refinement is refused when the mean of d is over 2 of its standard
// errors. A held-out point is reconstructed from its own images, whose
// error both share, so the check has little power: a refinement that
// brings the DLTs closer to the truth raises the held-out RMS in about a
// quarter of trials (calibration_test.cc), and requiring that it fall
// refused those. Without control points, the moving markers are held out
// instead, in blocks of 0.25 s (the splines' smoothing correlates
// neighbouring frames), alternately in 2 folds: each fold's points
// triangulated and reprojected with the given DLTs at the clocks found, and
// with DLTs and clocks refined from the other fold; a block's mean squared
// reprojection error is a unit of the paired change. That check sees
// overfitting, not a bias the moving markers share across the recording.
// The DLT error over all the control points is not a check:
// the given DLTs were fitted to those very points, and it rises most where
// they had fitted the points' errors most (by up to 28% on trials where the
// refinement took the DLTs' projection error from 0.24 to 0.15 px).
// What is left of the DLTs' error once refined is their covariance at the
// solution, (J^T J)^-1 of the whitened residuals with every point's
// position, the offsets and the rates marginalised: it holds the control
// points' noise and survey and what the moving markers add, and is what the
// calibration's share of the intervals draws from (calibration_interval.h).
// Units: seconds, pixels, object units.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "dltsync/core/camera_source.h"
#include "dltsync/core/dlt_types.h"
#include "dltsync/core/sync_types.h"
#include "dltsync/dlt/calibrate.h"
#include "dltsync/sync/offset_search.h"

namespace dltsync {

struct CalibrationRefinement {
  CalibrationRefinementReport report;
  std::vector<Dlt> dlts;  // refined, or the given ones when not used
  // Where used: the refined DLTs' covariance, from the refinement's
  // Jacobian (CalibrationUncertainty::refined_covariance's layout), for
  // the calibration's share of the intervals.
  Eigen::MatrixXd covariance;
};

// control[c]: camera c's control-point observations (dlt/calibrate.h;
// empty, or empty for every camera: the given DLTs are the prior),
// found: FindOffsets' answer with `dlts` (ok and not ambiguous, DLTSYNC_CHECK;
// it may be undetermined: a line time that took up the calibration's error).
CalibrationRefinement RefineCalibration(const CameraSource& source, const std::vector<Dlt>& dlts,
                                        const std::vector<std::vector<ControlPointObservation>>& control,
                                        const SyncResult& found, const SyncOptions& options);

}  // namespace dltsync
