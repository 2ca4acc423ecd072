#include "dltsync/core/sync_types.h"

namespace dltsync {

const char* ToString(GenlockVerdict verdict) {
  switch (verdict) {
    case GenlockVerdict::kGenlocked:
      return "genlocked";
    case GenlockVerdict::kNotGenlocked:
      return "not-genlocked";
    case GenlockVerdict::kUndetermined:
      return "undetermined";
  }
  return "undetermined";
}

}  // namespace dltsync
