// Does one clock mapping fit the whole recording? The offset looked at in
// windows along it (drift.h), and on a recording longer than the sync span
// each camera's clock from windows that cover it.
//
// A reference recording at least 3 * kMinDriftWindowS long is looked at in
// windows: 3 up to SyncOptions::sync_span_s, and beyond it windows of
// sync_span_s / sync_windows that cover it. On such a long recording, where
// the search itself saw only sync_span_s of it, every determined camera's
// offset and rate (with --rate free) and their intervals come from the
// windows (FitClock, drift.h: the whole recording in the memory of one
// window), the calibration's share added as the search adds it
// (calibration_interval.h). A camera that the search left undetermined is
// first searched in each of the search's windows alone: where they pin a
// clock (one that drifts too far for the search at rate 1), the covering
// windows are cut around it. A clock from windows further than
// kMaxClockDrift from the stated rate (drift.h) is not taken, neither as a
// seed nor as the answer: its windows are pinned at different repeats of
// a movement, and the camera is undetermined. With the rate fixed, a camera whose covering
// windows follow a clock at another rate (its 95% interval leaving out 1,
// moving the offset by more than the tolerance over the recording) is
// undetermined: no constant offset fits, and the note says how far it
// moves. When an offset moves between windows beyond their intervals and
// the tolerance, once the clock found is taken off, that clock may not fit
// (a drifting clock with the rate fixed, or dropped fields):
// SyncResult::drift and offset_moves say so. That alone does not overrule
// the answer: the windows' intervals leave the calibration out (the same
// DLTs for all), and where the calibration's error changes with where the
// markers are, windows of a few frames can disagree by that much (the
// caliscope webcams: 78 ms at 6 frames/s). Units: seconds.
#pragma once

#include <vector>

#include "dltsync/core/camera_source.h"
#include "dltsync/core/dlt_types.h"
#include "dltsync/core/sync_types.h"
#include "dltsync/sync/offset_search.h"

namespace dltsync {

constexpr double kMinDriftWindowS = 0.8;

// Whether the windows give every clock of a reference recording length_s
// long (longer than the sync span): the search's own rate bootstrap is then
// not needed (its rate intervals are replaced).
bool ClocksComeFromWindows(double length_s, const SyncOptions& options);
inline double RecordingLength(const CameraData& extent) { return extent.last_time_s - extent.first_time_s; }

// *result: FindOffsets' answer on the whole recordings; its drift and
// offset_moves are set, and on a long recording its clocks as above.
void LookForDrift(const CameraSource& cameras, const std::vector<Dlt>& dlts, const SyncOptions& options,
                  SyncResult* result);

}  // namespace dltsync
