#include "pipeline/synchronise.h"

#include <cmath>

#include "dltsync/sync/drift.h"

namespace dltsync {

bool Synchronise(const CameraSource& cameras, const std::vector<Dlt>& dlts, const SyncOptions& options,
                 SyncResult* result, std::string* error) {
  if (!options.IsValid(error)) return false;
  if (dlts.size() != cameras.size()) {
    *error = std::to_string(dlts.size()) + " DLTs for " + std::to_string(cameras.size()) + " cameras";
    return false;
  }
  *result = FindOffsets(cameras, dlts, options);
  if (!result->ok) *error = result->message;
  return result->ok;
}

GenlockCheck CheckGenlock(const CameraSource& cameras, const std::vector<Dlt>& dlts, const SyncResult& whole,
                          const SyncOptions& options) {
  GenlockCheck check;
  for (size_t c = 0; c < whole.cameras.size(); ++c) {
    const CameraSync& cam = whole.cameras[c];
    if (!cam.is_reference &&
        (check.worst < 0 || std::abs(cam.offset_s) > std::abs(whole.cameras[check.worst].offset_s)))
      check.worst = static_cast<int>(c);
  }
  check.verdict = whole.genlock;
  check.reason = whole.reason;
  // Drift and dropped fields: the offset in windows along the recording.
  const CameraData& ref = cameras.Extent(whole.reference);
  if (ref.last_time_s - ref.first_time_s < 3 * kMinDriftWindowS) {
    check.drift = "recording too short to look for drift in windows";
    return check;
  }
  const DriftReport d = OffsetsInWindows(cameras, dlts, whole, options, 3);
  check.drift = d.summary;
  if (d.moves && check.verdict == GenlockVerdict::kGenlocked) {
    check.verdict = GenlockVerdict::kNotGenlocked;
    check.reason = "the offset moves along the recording";
  }
  return check;
}

}  // namespace dltsync
