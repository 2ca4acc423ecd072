#include "dltsync/sync/recording_clock.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "dltsync/sync/calibration_interval.h"
#include "dltsync/sync/drift.h"
#include "dltsync/sync/genlock.h"

namespace dltsync {

namespace {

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
    if (!clock.ok || !PlausibleClockRate(clock.rate)) continue;
    cs.offset_s = clock.offset_s;
    cs.rate = clock.rate;
    seeds[c] = true;
  }
  return seeds;
}

// With the rate held at 1, why no constant offset fits a camera's windows
// ("" when one does): their line, `free_line` (FitClock with the rate free),
// has a rate whose 95% interval leaves out 1 and that moves the offset by
// more than the tolerance over the recording.
std::string ConstantOffsetMisfit(const WindowClock& free_line, double length_s, double tolerance_s) {
  const double moves_s = std::abs(free_line.rate - 1.0) * length_s;
  if (!free_line.ok || (free_line.rate_ci95[0] <= 1.0 && 1.0 <= free_line.rate_ci95[1]) || moves_s <= tolerance_s)
    return "";
  std::ostringstream why;
  why.precision(1);
  why << std::fixed << "no constant offset fits: along the recording the offset moves by " << moves_s * 1e3
      << " ms, as with a clock at " << std::showpos << (free_line.rate - 1.0) * 1e6 << " ppm (" << std::noshowpos
      << free_line.windows << " windows); try --rate free";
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
    if (!PlausibleClockRate(clock.rate)) {
      cs.note = ImplausibleClockNote(clock.rate);
      continue;
    }
    cs.offset_s = clock.offset_s;
    cs.rate = clock.rate;
    std::copy(clock.offset_ci95_s, clock.offset_ci95_s + 2, cs.ci95_s);
    if (options.free_rate) std::copy(clock.rate_ci95, clock.rate_ci95 + 2, cs.rate_ci95);
    if (seeded[c]) {
      // The search's hyperbola was fitted at another minimum: none stands here.
      cs.sigma = cs.k = std::numeric_limits<double>::quiet_NaN();
      cs.candidates = {{cs.offset_s, cs.sigma, cs.rate}};
      cs.note.clear();
    }
    if (!options.free_rate)
      cs.note = ConstantOffsetMisfit(FitClock(d, static_cast<int>(c), true), length_s, options.tolerance_s);
    cs.candidates.front().offset_s = cs.offset_s;
    cs.candidates.front().rate = cs.rate;
    cs.clock_windows = clock.windows;
    cs.clock_windows_left_out = clock.left_out;
    cs.clock_scatter = clock.scatter;
  }
  // The windows' intervals leave the calibration out (the same DLTs for
  // all): its share, as the search measured it, is added (the line times
  // are the search's, their intervals already widened).
  std::vector<CalibrationShare> shares(result->cameras.size());
  for (size_t c = 0; c < result->cameras.size(); ++c)
    if (result->cameras[c].clock_windows > 0)
      shares[c] = {result->cameras[c].calibration_sigma_s, result->cameras[c].calibration_rate_sigma, 0.0};
  WidenIntervals(shares, result);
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
            " of the windows covering it pin its offset" +
            (options.free_rate ? " (its rate's interval, left to the windows, is not measured)" : "");
  return note;
}

}  // namespace

bool ClocksComeFromWindows(double length_s, const SyncOptions& options) {
  return length_s >= 3 * kMinDriftWindowS && length_s > options.sync_span_s;
}

// Does one constant offset (at the rate found) fit? The offset in windows
// along the recording; on a long one, the clocks from them.
void LookForDrift(const CameraSource& cameras, const std::vector<Dlt>& dlts, const SyncOptions& options,
                  SyncResult* result) {
  const double length_s = RecordingLength(cameras.Extent(result->reference));
  if (length_s < 3 * kMinDriftWindowS) {
    result->drift = "recording too short to look for drift in windows";
    return;
  }
  const bool long_recording = ClocksComeFromWindows(length_s, options);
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
  // A rolling shutter left out moves the offset with where the markers are
  // in the image: on the rendered trials with cam1's rows read out over
  // 15 ms and no line time given, the windows' offsets moved by 2.3 ms.
  if (d.moves && options.line_time_s.empty())
    result->drift +=
        "; if a camera's shutter rolls, give its line time (--line-time) or estimate it (--line-time free)";
}

}  // namespace dltsync
