#include "pipeline/synchronise.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "dltsync/dlt/camera_geometry.h"
#include "dltsync/sync/calibration_interval.h"
#include "dltsync/sync/calibration_refinement.h"
#include "dltsync/sync/drift.h"
#include "dltsync/sync/genlock.h"

namespace dltsync {

namespace {

// Why the refinement is not tried, or "" when it is.
std::string RefinementNotTried(const std::vector<std::vector<ControlPointObservation>>& control,
                               const SyncOptions& options, const SyncResult& found) {
  if (!options.refine_calibration) return "not asked for (--refine-calibration on)";
  if (std::all_of(control.begin(), control.end(), [](const auto& c) { return c.empty(); }))
    return "no control points: the DLTs are used as given";
  if (!found.determined) return "the offsets are not determined";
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
  const auto* points = control.empty() ? nullptr : &control;
  *result = FindOffsets(cameras, dlts, options, points);
  if (!result->ok) {
    *error = result->message;
    return false;
  }
  result->calibration.reason = RefinementNotTried(control, options, *result);
  if (!result->calibration.reason.empty()) return true;
  CalibrationRefinement refinement = RefineCalibration(cameras, dlts, control, *result, options);
  if (refinement.report.used) {
    SyncResult again = FindOffsets(cameras, refinement.dlts, options, points);
    if (again.ok && again.determined && SameMinima(*result, again)) {
      again.calibration = refinement.report;
      *result = std::move(again);
      *dlts_used = std::move(refinement.dlts);
      return true;
    }
    refinement.report.used = false;
    refinement.report.reason = "the search from the refined DLTs does not confirm the first answer";
  }
  result->calibration = refinement.report;
  return true;
}

// The windows the drift is looked for in: 3 along a recording up to the
// sync span, and windows of sync_span_s / sync_windows covering a longer one.
int DriftWindows(double length_s, const SyncOptions& options) {
  if (length_s <= options.sync_span_s) return 3;
  return static_cast<int>(std::ceil(length_s / (options.sync_span_s / options.sync_windows)));
}

// A reference longer than the sync span: each determined camera's clock
// from the windows that cover the recording (the search saw sync_span_s of
// it), its interval widened by the calibration's share as the search's was.
// Returns what the drift summary adds: the cameras left with the search's.
std::string ClocksFromWindows(const DriftReport& d, const SyncOptions& options, SyncResult* result) {
  std::vector<std::string> too_few;
  for (size_t c = 0; c < result->cameras.size(); ++c) {
    CameraSync& cs = result->cameras[c];
    if (cs.is_reference || !cs.note.empty()) continue;
    const WindowClock clock = FitClock(d, static_cast<int>(c), options.free_rate);
    if (!clock.ok) {
      too_few.push_back(cs.name);
      continue;
    }
    cs.offset_s = clock.offset_s;
    cs.rate = clock.rate;
    std::copy(clock.offset_ci95_s, clock.offset_ci95_s + 2, cs.ci95_s);
    if (options.free_rate) std::copy(clock.rate_ci95, clock.rate_ci95 + 2, cs.rate_ci95);
    cs.candidates.front().offset_s = cs.offset_s;
    cs.clock_windows = clock.windows;
  }
  std::vector<double> share;
  for (const CameraSync& cs : result->cameras) share.push_back(cs.clock_windows > 0 ? cs.calibration_sigma_s : 0.0);
  WidenIntervals(share, result);
  DecideGenlock(options.tolerance_s, result);
  std::string note;
  for (const std::string& name : too_few)
    note += "; " + name + "'s clock is the search's (from " + std::to_string(options.sync_windows) +
            " windows of the recording): fewer than " + std::to_string(kMinClockWindows) +
            " of the windows covering it pin its offset";
  return note;
}

// Does one constant offset (at the rate found) fit? The offset in windows
// along the recording; on a long one, the clocks from them.
void LookForDrift(const CameraSource& cameras, const std::vector<Dlt>& dlts, const SyncOptions& options,
                  SyncResult* result) {
  const CameraData& ref = cameras.Extent(result->reference);
  const double length_s = ref.last_time_s - ref.first_time_s;
  if (length_s < 3 * kMinDriftWindowS) {
    result->drift = "recording too short to look for drift in windows";
    return;
  }
  DriftReport d = OffsetsInWindows(cameras, dlts, *result, options, DriftWindows(length_s, options));
  if (length_s > options.sync_span_s) {
    const std::string too_few = ClocksFromWindows(d, options, result);
    DescribeDrift(*result, options.tolerance_s, &d);
    d.summary += too_few;
  }
  result->drift = d.summary;
  result->offset_moves = d.moves;
  if (d.moves && !options.free_rate) result->drift += "; if a clock runs at another rate, try --rate free";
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
  if (whole.offset_moves && check.verdict == GenlockVerdict::kGenlocked) {
    check.verdict = GenlockVerdict::kNotGenlocked;
    check.reason = "the offset moves along the recording";
  }
  return check;
}

}  // namespace dltsync
