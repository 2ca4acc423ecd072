// The pipeline's synchronisation stage: every camera's clock mapping onto
// the reference, its 95% interval and the genlock verdict (FindOffsets,
// sync/offset_search.h), and check-genlock's look for drift along the
// recording (sync/drift.h).
//
// Where SyncOptions::refine_calibration asks for it, a determined answer is
// followed by the calibration refined jointly with the timing
// (sync/calibration_refinement.h: the control points, or without them the
// given DLTs, hold the world frame; auto does not try it without them) and
// the search again from the refined DLTs. Its answer stands, with the
// calibration's share added to the intervals, unless it is ambiguous or
// less determined than the first; it may settle on another minimum than the
// first (CalibrationRefinementReport::moved_minimum). Otherwise the first
// answer stands, and the report says why.
#pragma once

#include <string>

#include "dltsync/core/camera_source.h"
#include "dltsync/core/dlt_types.h"
#include "dltsync/dlt/calibrate.h"
#include "dltsync/sync/offset_search.h"
#include "dltsync/sync/recording_clock.h"

namespace dltsync {

// Fails first, naming the pair, when two cameras cannot triangulate
// (dlt/camera_geometry.h) at the control points, or where the cameras look.
// The recording is then looked at in windows for whether one clock fits
// it, and on a recording longer than the sync span every clock comes from
// windows that cover it (sync/recording_clock.h); the commands warn when
// the offset moves.
// control[c]: camera c's control-point observations (none: the given DLTs
// are the refinement's prior).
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

GenlockCheck CheckGenlock(const SyncResult& whole);

}  // namespace dltsync
