// The genlock verdict for a tolerance T (interface.md):
//   genlocked      every camera's 95% interval lies inside [-T, T];
//   not-genlocked  some camera's interval lies wholly outside it;
//   undetermined   otherwise, and always when an offset is ambiguous or not
//                  pinned down by the motion.
#pragma once

#include "dltsync/core/sync_types.h"

namespace dltsync {

// Sets result->genlock and result->reason from the cameras' intervals, notes,
// result->ambiguous and result->determined.
void DecideGenlock(double tolerance_s, SyncResult* result);

}  // namespace dltsync
