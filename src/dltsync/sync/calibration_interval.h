// The calibration's share of each offset's error, for the 95% interval.
//
// The control points' image positions are medians over many frames, so
// what is left in them is mostly frozen (a static tag's detection bias),
// and it reaches the offset through the DLTs: the same for every frame, so
// the bootstrap over frames (bootstrap.h) cannot see it. Its size, camera
// c's control-point noise per coordinate,
//   sigma_c^2 = sum of squared reprojection residuals / (2 n_c - p_c)
// (n_c points, p_c DLT coefficients), is propagated by simulation: each of
// kCalibrationReplicates replicates displaces every control point's image
// position by independent N(0, sigma_c^2) per coordinate, recalibrates
// every camera (its model, from its DLT), and re-finds each camera's offset
// by the hyperbola at the mapping found (the others held there). A camera's
// calibration_sigma_s is the standard deviation of its replicated offsets,
// and its interval's half-widths h become sqrt(h^2 + (1.96 sigma)^2).
// Units: seconds, pixels.
#pragma once

#include <vector>

#include "dltsync/core/sync_types.h"
#include "dltsync/dlt/calibrate.h"
#include "dltsync/sync/objective.h"
#include "dltsync/sync/offset_search.h"

namespace dltsync {

constexpr int kCalibrationReplicates = 40;

// Camera c's control-point noise, px per coordinate (0: too few points).
double ControlPointNoisePx(const Dlt& dlt, const std::vector<ControlPointObservation>& points);

// Per camera, the calibration's share of the offset's standard deviation
// (0 for the reference, and NaN where fewer than half of the replicates
// gave an offset). control[c]: camera c's control points; maps: the
// mappings found; scene: the search's, with its DLTs.
std::vector<double> CalibrationOffsetSigma(const SyncScene& scene,
                                           const std::vector<std::vector<ControlPointObservation>>& control,
                                           const std::vector<ClockMapping>& maps, const SyncOptions& options);

// Every non-reference camera's interval widened by its share (a NaN share
// makes it unbounded: the calibration's effect could not be measured).
void WidenIntervals(const std::vector<double>& calibration_sigma_s, SyncResult* result);

}  // namespace dltsync
