#include "pipeline/synchronise.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "dltsync/dlt/camera_geometry.h"
#include "dltsync/sync/calibration_interval.h"
#include "dltsync/sync/calibration_refinement.h"
#include "dltsync/sync/recording_clock.h"

namespace dltsync {

namespace {

// Why the refinement is not tried, or "" when it is.
std::string RefinementNotTried(const std::vector<Dlt>& dlts,
                               const std::vector<std::vector<ControlPointObservation>>& control,
                               const SyncOptions& options, const SyncResult& found) {
  using Refinement = SyncOptions::Refinement;
  if (options.refine_calibration == Refinement::kOff) return "turned off (--refine-calibration off)";
  // From the given DLTs alone it is tried only when asked for: on the
  // caliscope webcams (a board moving slowly at 6 frames/s) it moved the
  // offsets away from their capture timestamps, beyond the intervals.
  if (options.refine_calibration == Refinement::kAuto &&
      std::all_of(control.begin(), control.end(), [](const auto& c) { return c.empty(); }))
    return "no control points: the DLTs are used as given (--refine-calibration on refines them, the given DLTs "
           "as the prior)";
  if (options.refine_calibration == Refinement::kAuto && !options.AnyLineTimeFree() &&
      std::all_of(dlts.begin(), dlts.end(), [](const Dlt& d) { return d.distortion_terms == 0; }))
    return "not needed: no DLT has distortion terms and no line time is free (--refine-calibration on refines "
           "these too)";
  // An undetermined answer is refined too where it is one minimum: a line
  // time that took up the calibration's error is what the refinement pins
  // down. Of several minima, it could not tell which to start from.
  if (found.ambiguous) return "the offsets are ambiguous";
  return "";
}

// Where the scene is: the control points' centroid, or where the cameras
// look together.
std::optional<Eigen::Vector3d> ScenePoint(const std::vector<Dlt>& dlts,
                                          const std::vector<std::vector<ControlPointObservation>>& control) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (const auto& camera : control)
    for (const ControlPointObservation& o : camera) sum += o.point_in_world, ++n;
  if (n > 0) return Eigen::Vector3d(sum / n);
  return WhereTheCamerasLook(dlts);
}

// The second answer's offsets are the first's minima (within half a frame).
bool SameMinima(const SyncResult& first, const SyncResult& second) {
  for (size_t c = 0; c < first.cameras.size(); ++c)
    if (std::abs(first.cameras[c].offset_s - second.cameras[c].offset_s) > 0.5 * first.cameras[c].frame_period_s)
      return false;
  return true;
}

// The search over the whole recording, with the refinement when asked for.
bool SynchroniseWhole(const CameraSource& cameras, const std::vector<Dlt>& dlts,
                      const std::vector<std::vector<ControlPointObservation>>& control, const SyncOptions& options,
                      SyncResult* result, std::vector<Dlt>* dlts_used, std::string* error) {
  if (!options.IsValid(error)) return false;
  if (dlts.size() != cameras.size() || (!control.empty() && control.size() != cameras.size())) {
    *error = std::to_string(dlts.size()) + " DLTs for " + std::to_string(cameras.size()) + " cameras";
    return false;
  }
  std::vector<std::string> names;
  for (size_t c = 0; c < cameras.size(); ++c) names.push_back(cameras.Extent(c).name);
  if (!CheckTriangulation(dlts, names, ScenePoint(dlts, control), error)) return false;
  *dlts_used = dlts;
  const CalibrationUncertainty given{control, {}};
  const CalibrationUncertainty* points = control.empty() ? nullptr : &given;
  // Where the windows give the rates' intervals, the search's bootstrap of
  // them (most of its time on a long recording) is left out.
  SyncOptions search = options;
  if (options.reference >= 0 && static_cast<size_t>(options.reference) < cameras.size() &&
      ClocksComeFromWindows(RecordingLength(cameras.Extent(options.reference)), options) && !options.AnyLineTimeFree())
    search.rate_bootstrap_replicates = 0;
  *result = FindOffsets(cameras, dlts, search, points);
  if (!result->ok) {
    *error = result->message;
    return false;
  }
  result->calibration.reason = RefinementNotTried(dlts, control, options, *result);
  if (!result->calibration.reason.empty()) return true;
  CalibrationRefinement refinement = RefineCalibration(cameras, dlts, control, *result, options);
  if (refinement.report.used) {
    // The share comes from the refinement's covariance, with control points or without.
    const CalibrationUncertainty refined{control, refinement.covariance};
    SyncResult again = FindOffsets(cameras, refinement.dlts, search, &refined);
    // Taken where it is no less determined than the first answer. Its
    // minimum may be another than the first's: the refined DLTs, checked on
    // held-out data, then prefer it (the Pose2Sim trial's cameras 3 and 4:
    // +83.9 ms from the given DLTs, +50.4 refined, truth +50.0).
    if (again.ok && !again.ambiguous && (again.determined || !result->determined)) {
      refinement.report.moved_minimum = !SameMinima(*result, again);
      again.calibration = refinement.report;
      *result = std::move(again);
      *dlts_used = std::move(refinement.dlts);
      return true;
    }
    refinement.report.used = false;
    refinement.report.reason = "the search from the refined DLTs is ambiguous or less determined than the first";
  }
  result->calibration = refinement.report;
  return true;
}

}  // namespace

bool Synchronise(const CameraSource& cameras, const std::vector<Dlt>& dlts,
                 const std::vector<std::vector<ControlPointObservation>>& control, const SyncOptions& options,
                 SyncResult* result, std::vector<Dlt>* dlts_used, std::string* error) {
  if (!SynchroniseWhole(cameras, dlts, control, options, result, dlts_used, error)) return false;
  LookForDrift(cameras, *dlts_used, options, result);
  return true;
}

GenlockCheck CheckGenlock(const SyncResult& whole) {
  GenlockCheck check;
  for (size_t c = 0; c < whole.cameras.size(); ++c) {
    const CameraSync& cam = whole.cameras[c];
    if (!cam.is_reference &&
        (check.worst < 0 || std::abs(cam.offset_s) > std::abs(whole.cameras[check.worst].offset_s)))
      check.worst = static_cast<int>(c);
  }
  check.verdict = whole.genlock;
  check.reason = whole.reason;
  check.drift = whole.drift;
  if (whole.offset_moves && check.verdict != GenlockVerdict::kNotGenlocked) {
    check.verdict = GenlockVerdict::kNotGenlocked;
    check.reason = "the offset moves along the recording";
  }
  return check;
}

}  // namespace dltsync
