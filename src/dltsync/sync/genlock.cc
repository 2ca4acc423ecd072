#include "dltsync/sync/genlock.h"

#include <cmath>
#include <sstream>

namespace dltsync {

void DecideGenlock(double tolerance_s, SyncResult* result) {
  result->tolerance_s = tolerance_s;
  std::ostringstream why;
  why.precision(3);
  if (!result->ok) {
    result->genlock = GenlockVerdict::kUndetermined;
    result->reason = result->message;
    return;
  }
  for (const CameraSync& c : result->cameras)
    if (!c.is_reference && !c.note.empty()) {
      result->genlock = GenlockVerdict::kUndetermined;
      result->reason = c.name + ": " + c.note;
      return;
    }
  bool all_inside = true;
  for (const CameraSync& c : result->cameras) {
    if (c.is_reference) continue;
    const double lo_ms = c.ci95_s[0] * 1e3, hi_ms = c.ci95_s[1] * 1e3;
    if (c.ci95_s[0] > tolerance_s || c.ci95_s[1] < -tolerance_s) {
      why << std::fixed << c.name << " is offset by " << c.offset_s * 1e3 << " ms (95% interval " << lo_ms << " to "
          << hi_ms << " ms), outside the tolerance of +/-" << tolerance_s * 1e3 << " ms";
      result->genlock = GenlockVerdict::kNotGenlocked;
      result->reason = why.str();
      return;
    }
    if (c.ci95_s[0] < -tolerance_s || c.ci95_s[1] > tolerance_s) all_inside = false;
  }
  if (all_inside) {
    why << std::fixed << "every camera's 95% interval lies within +/-" << tolerance_s * 1e3 << " ms";
    result->genlock = GenlockVerdict::kGenlocked;
  } else {
    why << std::fixed << "an interval straddles the tolerance of +/-" << tolerance_s * 1e3
        << " ms: the data cannot tell whether the cameras are within it";
    result->genlock = GenlockVerdict::kUndetermined;
  }
  result->reason = why.str();
}

}  // namespace dltsync
