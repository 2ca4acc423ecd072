// The pipeline's synchronisation stage: every camera's clock mapping onto
// the reference, its 95% interval and the genlock verdict (FindOffsets,
// sync/offset_search.h), and check-genlock's look for drift along the
// recording (sync/drift.h).
//
// With control points (and SyncOptions::refine_calibration), a determined
// answer is followed by the calibration refined jointly with the timing
// (sync/calibration_refinement.h) and the search again from the refined
// DLTs; its answer stands, with the calibration's share added to the
// intervals, unless it is not determined or moves an offset by more than
// half a frame (a different minimum): then the first answer stands, and
// the report says why.
#pragma once

#include <string>

#include "dltsync/core/camera_source.h"
#include "dltsync/core/dlt_types.h"
#include "dltsync/dlt/calibrate.h"
#include "dltsync/sync/offset_search.h"

namespace dltsync {

// Fails first, naming the pair, when two cameras cannot triangulate
// (dlt/camera_geometry.h) at the control points, or where the cameras look.
// A reference recording at least 3 * kMinDriftWindowS long is then looked
// at in windows (sync/drift.h): 3 up to SyncOptions::sync_span_s, and
// beyond it windows of sync_span_s / sync_windows that cover it. On such a
// long recording, where the search itself saw only sync_span_s of it, every
// determined camera's offset and rate (with --rate free) and their
// intervals come from the windows (FitClock: the whole recording in the
// memory of one window), the calibration's share added as the search adds
// it. A camera that the search left undetermined is first searched in each
// of the search's windows alone: where they pin a clock (one that drifts
// too far for the search at rate 1), the covering windows are cut around
// it. With the rate fixed, a camera whose covering windows follow a clock
// at another rate (its 95% interval leaving out 1, moving the offset by
// more than the tolerance over the recording) is undetermined: no constant
// offset fits, and the note says how far it moves. When an offset moves
// between windows beyond their intervals and the tolerance, once the clock
// found is taken off, that clock may not fit (a drifting clock with the
// rate fixed, or dropped fields): SyncResult::drift and offset_moves say
// so, and the commands warn. That warning alone does not overrule the
// answer: the windows' intervals leave the calibration out (the same DLTs
// for all), and where the calibration's error changes with where the
// markers are, windows of a few frames can disagree by that much (the
// caliscope webcams: 78 ms at 6 frames/s).
// control[c]: camera c's control-point observations (none: no refinement).
// *dlts_used: the DLTs the result comes from. False with the search's
// message when it could not run.
bool Synchronise(const CameraSource& cameras, const std::vector<Dlt>& dlts,
                 const std::vector<std::vector<ControlPointObservation>>& control, const SyncOptions& options,
                 SyncResult* result, std::vector<Dlt>* dlts_used, std::string* error);

// check-genlock's answer, from Synchronise's result: its verdict, overruled
// to not-genlocked when the offset moves along the recording (genlocked
// cameras cannot drift; windows that pin different offsets say so even
// where the whole answer is undetermined), and what the windows showed.
struct GenlockCheck {
  GenlockVerdict verdict = GenlockVerdict::kUndetermined;
  std::string reason;  // in a sentence a user understands
  std::string drift;   // what the windows showed, one sentence
  int worst = -1;      // the non-reference camera with the largest |offset|
};

constexpr double kMinDriftWindowS = 0.8;
GenlockCheck CheckGenlock(const SyncResult& whole);

}  // namespace dltsync
