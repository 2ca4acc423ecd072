// What the detections' noise alone would leave of R (sync/objective.h): R
// far above it says that the model leaves something out that the motion
// shows (a rolling shutter not given, a lens the DLT model lacks, cameras
// that do not see the same instants), which the drift windows cannot see
// where it stays the same along the recording.
//
// Camera c's detection noise sigma_c, px per coordinate, is its splines'
// residuals over their degrees of freedom, sqrt(sum n rms^2 / sum (n - df))
// over its runs (DetectionNoisePx). A spline's value at an instant carries
// variance sigma_c^2 phi, phi = df / n of its run: the mean variance of a
// linear smoother's values is sigma^2 tr(S S^T) / n <= sigma^2 tr(S) / n, so
// this is an upper bound (R_noise errs high). A point's planes (2 a camera,
// their distances d from the point) move with the camera's image position
// by J_c = dd_c / d(u, v), 2x2, by finite differences through
// ObservationPlanes (distortion models included). With w the planes'
// weights, A the unit normals (2n x 3) and H = W^1/2 A (A^T W A)^-1 A^T W^1/2
// the weighted least-squares point's hat matrix, the expected weighted sum
// of squared distances is
//   E[sum w d^2] = tr((I - H) W^1/2 Sigma W^1/2),
//   Sigma = blockdiag_c(sigma_c^2 J_c diag(phi_u, phi_v) J_c^T),
// E[r^2] = that / (2 sum w) (PointR2), and
//   R_noise^2 = sum_p W_p E[r_p^2] / sum_p W_p
// over the points GlobalR2Sum sums, at the same mappings. Object units.
#pragma once

#include <string>
#include <vector>

#include "dltsync/sync/objective.h"

namespace dltsync {

// R above this many times R_noise is not noise. Measured ratios (R / R_noise,
// the DLTs as calibrated): the rendered smoke trials 0.7-1.7 (8 trials: vault,
// tumble, giant circles, rings), caliscope's 4-camera recording 1.04, the
// Pose2Sim trial 3.4 (OpenPose keypoints; its DLTs reproject the held-out
// moving markers at 27-29 px); a rolling shutter of 15 ms left out 17-22
// (accuracy_eval's "line time ignored", 4 trials, each offset biased by
// 7.4 ms); a barrel lens under an 11-parameter DLT 78-83 (1.3-1.4 for the
// same scene without the distortion).
constexpr double kUnexplainedResidualFactor = 4.0;

// The warning for R far above R_noise (empty where it is not).
std::string UnexplainedResidualNote(double rms_distance, double noise_rms_distance);

// Camera cam's detection noise, px per coordinate (0: no spline); cam < 0:
// every camera's pooled.
double DetectionNoisePx(const SyncScene& scene, int cam = -1);

// R_noise at the mappings (NaN where no point is covered).
double NoiseRmsDistance(const SyncScene& scene, const std::vector<ClockMapping>& maps);

}  // namespace dltsync
