// The calibration's share of the error of what the search estimates (each
// camera's offset, and its rate and line time where they are free), for
// the 95% intervals.
//
// The control points' image positions are medians over many frames, so
// what is left in them is mostly frozen (a static tag's detection bias),
// and it reaches the estimates through the DLTs: the same for every frame,
// so the bootstrap over frames (bootstrap.h) cannot see it. Its size, camera
// c's control-point noise per coordinate,
//   sigma_c^2 = sum of squared reprojection residuals / (2 n_c - p_c)
// (n_c points, p_c DLT coefficients), is propagated by simulation: each of
// kCalibrationReplicates replicates displaces every control point's image
// position by independent N(0, sigma_c^2) per coordinate, recalibrates
// every camera (its model, from its DLT), and solves again what the search
// solved at the mapping found: each camera's offset by the hyperbola (the
// others held there) over the window and points of the slice that the
// search settled on, or, where rates or line times are free, every
// mapping jointly (joint_refinement.h: a line time takes up part of a
// calibration's error, and moves the offsets with it). A camera's share is
// the standard deviation of its replicated estimates, and each interval's
// half-widths h become sqrt(h^2 + (1.96 sigma)^2).
// DLTs that the joint refinement made (calibration_refinement.h) are pinned
// down by the moving markers too, so the control points alone overstate
// their error: their replicates are drawn instead from the refinement's
// covariance of them, every camera's coefficients jointly (N(0, C) by its
// eigen-decomposition), and solved again in the same way.
// Units: seconds, pixels.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "dltsync/core/sync_types.h"
#include "dltsync/dlt/calibrate.h"
#include "dltsync/sync/objective.h"
#include "dltsync/sync/offset_search.h"

namespace dltsync {

constexpr int kCalibrationReplicates = 40;
constexpr int kDltCoefficients = 16;  // L1..L11 and D1..D5, a camera in a covariance

// What is known of the DLTs' error. control[c]: the control points camera
// c's DLT was calibrated from; refined_covariance: where the DLTs were
// refined, their covariance (kDltCoefficients rows a camera, camera after
// camera: L1..L11 then D1..D5, zero for the terms not in use), from which
// the replicates are then drawn; empty otherwise. Either one describes the
// error: DLTs refined from the given ones alone have a covariance and no
// control points.
struct CalibrationUncertainty {
  std::vector<std::vector<ControlPointObservation>> control;
  Eigen::MatrixXd refined_covariance;
  // Whether there is anything to draw the DLTs' error from, for `cameras`
  // cameras (a covariance of the wrong size fails the replicates' check).
  bool Describes(size_t cameras) const { return refined_covariance.size() > 0 || control.size() == cameras; }
};

// Camera c's control-point noise, px per coordinate (0: too few points).
double ControlPointNoisePx(const Dlt& dlt, const std::vector<ControlPointObservation>& points);

// Per camera, the calibration's share of the standard deviations: of the
// offset (s), the rate, and the line time (s a row); 0 for the reference's
// offset and rate and for what is not estimated, NaN where fewer than half
// of the replicates gave an answer. maps: the mappings found; scene: the
// search's, with its DLTs.
struct CalibrationShare {
  double offset_s = 0.0, rate = 0.0, line_time_s = 0.0;
};
std::vector<CalibrationShare> CalibrationShares(const SyncScene& scene, const CalibrationUncertainty& calibration,
                                                const std::vector<ClockMapping>& maps, const SyncOptions& options);

// Every interval widened by its share: each non-reference camera's offset,
// and the rates and line times that have intervals (a NaN share makes the
// interval unbounded: the calibration's effect could not be measured).
void WidenIntervals(const std::vector<CalibrationShare>& shares, SyncResult* result);

}  // namespace dltsync
