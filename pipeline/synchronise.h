// The pipeline's synchronisation stage: every camera's clock mapping onto
// the reference, its 95% interval and the genlock verdict (FindOffsets,
// sync/offset_search.h), and check-genlock's look for drift along the
// recording (sync/drift.h).
#pragma once

#include <string>

#include "dltsync/core/camera_source.h"
#include "dltsync/core/dlt_types.h"
#include "dltsync/sync/offset_search.h"

namespace dltsync {

// FindOffsets; false with its message when the search could not run.
bool Synchronise(const CameraSource& cameras, const std::vector<Dlt>& dlts, const SyncOptions& options,
                 SyncResult* result, std::string* error);

// check-genlock's answer: the whole recording's verdict, overruled to
// not-genlocked when the offset moves between windows along it.
struct GenlockCheck {
  GenlockVerdict verdict = GenlockVerdict::kUndetermined;
  std::string reason;  // in a sentence a user understands
  std::string drift;   // what the windows showed, one sentence
  int worst = -1;      // the non-reference camera with the largest |offset|
};

// The recording is looked at in 3 windows of the reference when it is at
// least 3 * kMinDriftWindowS long, else not at all (said in drift).
constexpr double kMinDriftWindowS = 0.8;
GenlockCheck CheckGenlock(const CameraSource& cameras, const std::vector<Dlt>& dlts, const SyncResult& whole,
                          const SyncOptions& options);

}  // namespace dltsync
