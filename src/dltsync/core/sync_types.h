// What the offset search finds: per camera, the time mapping onto the
// reference clock, its uncertainty, and the verdict (interface.md, "Offset").
//
// An instant that camera i stamps t happened at  rate * t + offset_s  on the
// reference clock. The reference has rate 1, offset 0.
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace dltsync {

enum class GenlockVerdict { kGenlocked, kNotGenlocked, kUndetermined };
const char* ToString(GenlockVerdict verdict);

struct OffsetCandidate {
  double offset_s = 0.0;
  double global_rms_distance = 0.0;  // R at this offset, object units
  double rate = 1.0;                 // the clock's rate it was found at (ClockMapping)
};

// How a camera's clock maps onto the reference clock: the one type for it,
// used by the sync, the reconstruction, the report and the drift windows.
// line_time_s: the camera's rolling shutter, s a row (core/rolling_shutter.h):
// an observation at row v of a frame stamped t was taken at t + line_time_s
// * v on the camera's clock, and that instant is what the mapping maps.
struct ClockMapping {
  double offset_s = 0.0;  // t_ref = rate * t_cam + offset_s
  double rate = 1.0;
  double line_time_s = 0.0;
  double ToReference(double t_cam_s) const { return rate * t_cam_s + offset_s; }
  double ToCamera(double t_ref_s) const { return (t_ref_s - offset_s) / rate; }
};

// One camera's answer: its clock mapping (offset_s, rate) and how sure it is.
struct CameraSync : ClockMapping {
  std::string name;
  bool is_reference = false;
  double ci95_s[2] = {0.0, 0.0};  // 95% interval for offset_s
  // 95% interval for rate, when it was estimated (free rate) and the
  // bootstrap could measure it; NaN otherwise. [1, 1] for the reference.
  double rate_ci95[2] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  // With the line time estimated (--line-time free): whether it was, its 95%
  // interval (NaN where the bootstrap could not measure it), and why it is
  // not trusted where it is not (line_time_note empty otherwise).
  bool line_time_estimated = false;
  double line_time_ci95[2] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  std::string line_time_note;
  double frame_period_s = 0.0;  // median step between this camera's frames
  // The hyperbola R^2 = sigma^2 + k^2 (t - offset_s)^2 fitted to R against
  // this camera's offset (others at their best): sigma in object units, k in
  // object units per second.
  double sigma = 0.0;
  double k = 0.0;
  // The reference time (s) that offset_s is the local offset of, where the
  // true clock runs at another rate than the one fitted (a drift window
  // fitted at rate 1): the points' times weighted by how much each pins the
  // offset, the curvature of its r^2 against it (the final hyperbola's
  // slice). NaN where it was not measured.
  double pinned_at_s = std::numeric_limits<double>::quiet_NaN();
  // The coarse scan of R (object units) against this camera's offset (s),
  // paired with the reference alone. Empty for the reference.
  std::vector<std::pair<double, double>> curve;
  // Minima that fit nearly as well, best first (one entry when unambiguous).
  std::vector<OffsetCandidate> candidates;
  std::string note;  // why this camera's offset is not trusted, if it is not
  // The calibration's share of offset_s's standard deviation, s, included
  // in ci95_s (sync/calibration_interval.h); 0 when no control points were
  // given, NaN when it could not be measured (the interval is then unbounded).
  double calibration_sigma_s = 0.0;
  // The same for the rate and the line time (s a row) where they are
  // estimated, included in rate_ci95 and line_time_ci95; 0 otherwise.
  double calibration_rate_sigma = 0.0;
  double calibration_line_time_sigma_s = 0.0;
  // A reference longer than the sync span: offset_s, rate and their
  // intervals come from this many windows covering the recording
  // (sync/drift.h, FitClock); 0 where they come from the search itself.
  int clock_windows = 0;
  int clock_windows_left_out = 0;  // pinned it but lay off the line (FitClock's outliers)
  double clock_scatter = 1.0;      // the windows' scatter about the line, in their own sigmas
};

// What the joint refinement of the calibration with the timing did
// (sync/calibration_refinement.h). Errors in object units.
struct CalibrationRefinementReport {
  bool tried = false;               // asked for, and every offset was determined
  bool used = false;                // the result comes from the refined DLTs
  std::string reason;               // why it was not tried or not used; empty when used
  int control_points = 0;           // with a survey, seen by some camera
  int image_observations = 0;       // image positions fitted (control points and moving markers)
  double survey_sigma = 0.0;        // the control points' stated survey uncertainty (0: none given)
  double prior_sigma_px = 0.0;      // without control points: the given DLTs' prior (0: control points)
  double pixel_sigma_px = 0.0;      // the moving markers' image noise the residuals show, per coordinate
  double detection_sigma_px = 0.0;  // their detections' noise about the splines, which weights them
  double control_sigma_px = 0.0;    // the control points' (from the given calibration's residuals)
  double dlt_error_before = 0.0, dlt_error_after = 0.0;  // control points reconstructed, RMS
  // The same for points left out of the fit; without control points, the
  // moving markers' reprojection error there, px RMS a point.
  double held_out_before = 0.0, held_out_after = 0.0;
  // The held-out squared errors' paired change, refined minus given, over
  // its standard error (calibration_refinement.h): positive, worse.
  double held_out_change_sd = 0.0;
  // The search from the refined DLTs settled on another minimum than the
  // given DLTs' (some offset more than half a frame away).
  bool moved_minimum = false;
};

struct SyncResult {
  bool ok = false;  // false: the search could not run (message says why)
  std::string message;
  std::vector<CameraSync> cameras;   // in input order
  int reference = 0;                 // index into cameras
  double global_rms_distance = 0.0;  // R at the joint optimum, object units
  // What the detections' noise alone would leave of R there
  // (sync/residual_noise.h), object units; NaN where not measured.
  double noise_rms_distance = std::numeric_limits<double>::quiet_NaN();
  // Where R is far above that (kUnexplainedResidualFactor): a warning that
  // names what the model may leave out; empty otherwise.
  std::string residual_note;
  int frames_used = 0;  // reference frames that gave points
  int markers_used = 0;
  GenlockVerdict genlock = GenlockVerdict::kUndetermined;
  std::string reason;  // the verdict in a sentence a user understands
  double tolerance_s = 0.0005;
  bool ambiguous = false;
  bool determined = false;  // every offset pinned down (not ambiguous, not flat)
  // Whether one constant offset fits the whole recording: the offset in
  // windows along it (pipeline/synchronise.h). drift: what they showed, one
  // sentence; offset_moves: some camera's offset moved beyond the windows'
  // intervals and the tolerance.
  std::string drift;
  bool offset_moves = false;
  bool interval_includes_calibration = false;  // control points given, or DLTs refined (calibration_sigma_s)
  CalibrationRefinementReport calibration;
};

}  // namespace dltsync
