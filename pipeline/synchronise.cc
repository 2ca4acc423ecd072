#include "pipeline/synchronise.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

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

// A long recording whose search left a camera undetermined, as a clock
// that drifts far along the sampled windows does (the coarse scan at rate 1
// smears: -960 ppm moves the offset by 288 ms over 5 minutes): each of the
// search's windows searched alone, every other camera whole, and the line
// through their local offsets (FitClock, rate free) as that camera's
// mapping, for the covering windows to be cut around. seeded[c]: camera c
// was so seeded.
constexpr int kMinSeedScanFrames = 20;
std::vector<bool> SeedDriftingClocks(const CameraSource& cameras, const std::vector<Dlt>& dlts,
                                     const SyncOptions& options, SyncResult* cut_around) {
  const size_t nc = cameras.size();
  std::vector<bool> seeds(nc, false);
  if (cut_around->determined) return seeds;
  SyncOptions window_options = options;
  window_options.free_rate = false;
  window_options.spline_cache = nullptr;
  window_options.line_time_s.clear();
  for (const CameraSync& cs : cut_around->cameras) window_options.line_time_s.push_back(cs.line_time_s);
  // Every window scans every allowed offset: together on as many frames as
  // the search's one scan (kMinSeedScanFrames at least each).
  window_options.coarse_max_frames = std::max(kMinSeedScanFrames, options.coarse_max_frames / options.sync_windows);
  DriftReport local;
  for (const TimeInterval& w : SyncWindows(cameras.Extent(cut_around->reference), options)) {
    std::vector<TimeInterval> within;
    for (size_t c = 0; c < nc; ++c) within.push_back({cameras.Extent(c).first_time_s, cameras.Extent(c).last_time_s});
    within[cut_around->reference] = w;
    const SyncResult r = FindOffsets(CamerasWithin(cameras, within), dlts, window_options);
    local.windows.push_back({w.begin_s, w.end_s, r.ok, r.message, r.cameras});
  }
  for (size_t c = 0; c < nc; ++c) {
    CameraSync& cs = cut_around->cameras[c];
    if (cs.is_reference || cs.note.empty()) continue;
    const WindowClock clock = FitClock(local, static_cast<int>(c), true);
    if (!clock.ok) continue;
    cs.offset_s = clock.offset_s;
    cs.rate = clock.rate;
    seeds[c] = true;
  }
  return seeds;
}

// With the rate held at 1, why no constant offset fits camera c's windows
// ("" when one does): their line, fitted with the rate free, has a rate
// whose 95% interval leaves out 1 and that moves the offset by more than
// the tolerance over the recording.
std::string ConstantOffsetMisfit(const DriftReport& d, int c, double length_s, double tolerance_s) {
  const WindowClock line = FitClock(d, c, true);
  if (!line.ok || (line.rate_ci95[0] <= 1.0 && 1.0 <= line.rate_ci95[1]) ||
      std::abs(line.rate - 1.0) * length_s <= tolerance_s)
    return "";
  std::ostringstream why;
  why.precision(1);
  why << std::fixed << "no constant offset fits: along the recording the offset moves by "
      << std::abs(line.rate - 1.0) * length_s * 1e3 << " ms, as with a clock at " << std::showpos
      << (line.rate - 1.0) * 1e6 << " ppm (" << std::noshowpos << line.windows << " windows); try --rate free";
  return why.str();
}

// A reference longer than the sync span: each determined (or seeded)
// camera's clock from the windows that cover the recording (the search saw
// sync_span_s of it), its interval widened by the calibration's share as
// the search's was (for a seeded camera that share is the search's, taken
// at its mapping). A seeded camera whose windows give a clock is then
// determined, its one candidate that clock. With the rate held at 1 every
// camera has the windows' mean offset, and is undetermined where no
// constant offset fits them (ConstantOffsetMisfit). Returns what the drift
// summary adds: the cameras left with the search's answer.
std::string ClocksFromWindows(const DriftReport& d, const SyncOptions& options, const std::vector<bool>& seeded,
                              double length_s, SyncResult* result) {
  std::vector<std::string> too_few;
  for (size_t c = 0; c < result->cameras.size(); ++c) {
    CameraSync& cs = result->cameras[c];
    if (cs.is_reference || !(cs.note.empty() || seeded[c])) continue;
    const WindowClock clock = FitClock(d, static_cast<int>(c), options.free_rate);
    if (!clock.ok) {
      too_few.push_back(cs.name);
      continue;
    }
    cs.offset_s = clock.offset_s;
    cs.rate = clock.rate;
    std::copy(clock.offset_ci95_s, clock.offset_ci95_s + 2, cs.ci95_s);
    if (options.free_rate) std::copy(clock.rate_ci95, clock.rate_ci95 + 2, cs.rate_ci95);
    if (seeded[c]) {
      cs.candidates = {{cs.offset_s, cs.sigma}};
      cs.note.clear();
    }
    if (!options.free_rate) cs.note = ConstantOffsetMisfit(d, static_cast<int>(c), length_s, options.tolerance_s);
    cs.candidates.front().offset_s = cs.offset_s;
    cs.clock_windows = clock.windows;
  }
  std::vector<double> share;
  for (const CameraSync& cs : result->cameras) share.push_back(cs.clock_windows > 0 ? cs.calibration_sigma_s : 0.0);
  WidenIntervals(share, result);
  result->ambiguous = false;
  result->determined = true;
  for (const CameraSync& cs : result->cameras) {
    result->ambiguous |= cs.candidates.size() > 1;
    result->determined &= cs.is_reference || cs.note.empty();
  }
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
  const bool long_recording = length_s > options.sync_span_s;
  SyncResult cut_around = *result;
  const std::vector<bool> seeded = long_recording ? SeedDriftingClocks(cameras, dlts, options, &cut_around)
                                                  : std::vector<bool>(cameras.size(), false);
  DriftReport d = OffsetsInWindows(cameras, dlts, cut_around, options, DriftWindows(length_s, options));
  if (long_recording) {
    const std::string too_few = ClocksFromWindows(d, options, seeded, length_s, result);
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
  if (whole.offset_moves && check.verdict != GenlockVerdict::kNotGenlocked) {
    check.verdict = GenlockVerdict::kNotGenlocked;
    check.reason = "the offset moves along the recording";
  }
  return check;
}

}  // namespace dltsync
