#include "dltsync/sync/camera_loader.h"

namespace dltsync {

std::vector<TimeInterval> SyncWindows(const CameraData& reference, const SyncOptions& options) {
  const double first = reference.first_time_s, last = reference.last_time_s, length = last - first;
  if (length <= options.sync_span_s) return {{first, last}};
  std::vector<TimeInterval> windows;
  const double half = 0.5 * options.sync_span_s / options.sync_windows;
  for (int i = 0; i < options.sync_windows; ++i) {
    const double centre = first + (i + 0.5) * length / options.sync_windows;
    windows.push_back({centre - half, centre + half});
  }
  return windows;
}

std::vector<TimeInterval> MappedWindows(const std::vector<TimeInterval>& windows, const ClockMapping& map,
                                        double margin_s) {
  std::vector<TimeInterval> out;
  for (const TimeInterval& w : windows)
    out.push_back({map.ToCamera(w.begin_s) - margin_s, map.ToCamera(w.end_s) + margin_s});
  return out;
}

}  // namespace dltsync
