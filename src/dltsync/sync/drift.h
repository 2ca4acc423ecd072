// Drift and dropped or repeated fields: the offset estimated in windows along
// the recording. Genlocked cameras keep one offset; a clock that drifts makes
// it move steadily, a dropped or repeated field makes it jump by a field.
// The reference recording is cut into num_windows equal spans; each other
// camera keeps the samples that its whole-recording mapping puts in the span
// (plus two frames), and FindOffsets runs on each window alone. Windows are
// compared only where they pin an offset: determined, with an interval at
// most a frame wide (drift.cc says why); the summary marks the others "?".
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
// samples). Each window is read from `cameras` as FindOffsets needs it (its
// memory bounded as FindOffsets' is, core/camera_source.h).
DriftReport OffsetsInWindows(const CameraSource& cameras, const std::vector<Dlt>& dlts, const SyncResult& whole,
                             const SyncOptions& options, int num_windows);

}  // namespace dltsync
