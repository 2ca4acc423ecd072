// Drift and dropped or repeated fields: the offset estimated in windows along
// the recording. Genlocked cameras keep one offset; a clock that drifts makes
// it move steadily, a dropped or repeated field makes it jump by a field.
// The reference recording is cut into num_windows equal spans; each other
// camera keeps the samples that its whole-recording mapping puts in the span
// (plus two frames), and FindOffsets runs on each window alone, every rate
// 1: a window's offset o_w is the local one at T_w (reference clock), the
// time its points pin it at (CameraSync::pinned_at_s: their times weighted
// by the curvature of their r^2), or its centre where that is not known. A
// clock 960 ppm off moves the offset by 9.6 ms across a 10 s window; read at
// the windows' centres, the covering windows' clock was 0.08 ms off on
// analytic pairs (bench/results/clock_eval.md), read where they pin it
// 0.003 ms. A clock t_ref = rate t + offset gives
//   o_w = T_w (1 - 1 / rate) + offset / rate,                          (1)
// constant for rate 1. The drift is what (1) at the whole answer's mapping
// leaves: windows are compared by o_w minus (1), and only where they pin an
// offset: determined, with an interval at most a frame wide (drift.cc says
// why); the summary marks the others "?".
//
// FitClock fits (1) to the windows that pin a camera (weighted least
// squares, weights from their intervals): a camera's rate and offset from
// windows that cover the whole recording, each read alone, so in the
// memory of one window. Units: seconds.
#pragma once

#include <string>
#include <vector>

#include "dltsync/core/digitised.h"
#include "dltsync/core/dlt_types.h"
#include "dltsync/core/sync_types.h"
#include "dltsync/sync/offset_search.h"

namespace dltsync {

struct WindowOffsets {
  double begin_s = 0.0, end_s = 0.0;  // span of the reference clock
  bool ok = false;                    // false: the window could not be synchronised (message says why)
  std::string message;
  std::vector<CameraSync> cameras;  // as in SyncResult
};

struct DriftReport {
  std::vector<WindowOffsets> windows;
  bool moves = false;   // some camera's offset differs between windows beyond their intervals and the tolerance
  std::string summary;  // one sentence
};

// whole: FindOffsets on the whole recordings (its mappings select the
// samples, and are what the drift is measured from). Each window is read
// from `cameras` as FindOffsets needs it (its memory bounded as
// FindOffsets' is, core/camera_source.h).
DriftReport OffsetsInWindows(const CameraSource& cameras, const std::vector<Dlt>& dlts, const SyncResult& whole,
                             const SyncOptions& options, int num_windows);
// report->moves and summary again, the drift measured from `whole`'s
// mappings (after they changed: FitClock).
void DescribeDrift(const SyncResult& whole, double tolerance_s, DriftReport* report);

// Camera c's clock from the windows that pin it: (1) fitted with the rate
// free, or the rate held at 1. The intervals are the fit's, scaled by
// sqrt(chi^2 / dof) where the windows scatter more than their intervals
// say, with Student's t for dof; windows whose local offset lies more than
// half a frame and kClockOutlierSigmas from the fit (in sigmas scaled by
// the residuals' median, which one outlier cannot inflate) are left out
// one at a time (another minimum in a repetitive movement).
struct WindowClock {
  bool ok = false;  // at least kMinClockWindows windows pin it
  int windows = 0;  // used
  int left_out = 0;
  double offset_s = 0.0, rate = 1.0;
  double offset_ci95_s[2] = {0.0, 0.0}, rate_ci95[2] = {1.0, 1.0};
  double scatter = 1.0;  // sqrt(chi^2 / dof), 1 with dof 0
};
constexpr int kMinClockWindows = 4;
constexpr double kClockOutlierSigmas = 5.0;
WindowClock FitClock(const DriftReport& report, int camera, bool free_rate);

// No camera clock runs further than this from its stated rate: quartz
// drifts by tens of ppm, the worst phone seen here by -960 ppm, and a
// 29.97 fps camera stamped 30 fps by -1000 ppm. A line through windows'
// offsets steeper than that joins windows pinned at different repeats of a
// movement (seen: +148,100 ppm, on a rendered 5-minute recording searched over
// +/-100 s), not one clock.
constexpr double kMaxClockDrift = 0.01;
bool PlausibleClockRate(double rate);
// Why a clock at `rate` is not taken (PlausibleClockRate false).
std::string ImplausibleClockNote(double rate);

}  // namespace dltsync
