#include "dltsync/sync/camera_loader.h"

#include <algorithm>
#include <cmath>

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

bool BuildSearchScene(const CameraSource& source, const std::vector<Dlt>& dlts, const SyncOptions& options,
                      const std::vector<TimeInterval>& windows, SyncLoader* loader, SyncScene* scene,
                      int* static_markers, std::string* error) {
  const int nc = static_cast<int>(source.size());
  std::vector<std::shared_ptr<const CameraData>> probes(nc);
  std::vector<const CameraData*> probe_pointers;
  for (int c = 0; c < nc; ++c) {
    if (!loader->Load(c, windows, &probes[c], error)) return false;
    probe_pointers.push_back(probes[c].get());
  }
  const std::set<std::string> moving = MovingMarkersOf(probe_pointers, options.min_motion_px);
  loader->set_moving(moving);
  std::vector<std::shared_ptr<const FittedCamera>> fitted;
  for (int c = 0; c < nc; ++c) fitted.push_back(loader->Fit(c, *probes[c]));
  *static_markers = BuildScene(source, *probes[options.reference], fitted, dlts, options.reference, moving, scene);
  scene->lowest_row_px.assign(nc, 0.0);
  for (int c = 0; c < nc; ++c)
    for (const Track& t : probes[c]->tracks)
      for (const TrackSample& s : t.samples) scene->lowest_row_px[c] = std::max(scene->lowest_row_px[c], s.v_px);
  return true;
}

bool AttachAtMappings(const CameraSource& source, const std::vector<ClockMapping>& maps,
                      const std::vector<TimeInterval>& windows, const SyncOptions& options, SyncLoader* loader,
                      SyncScene* scene, std::string* error) {
  const CameraData& ref_extent = source.Extent(options.reference);
  for (int c = 0; c < scene->num_cameras; ++c) {
    if (c == options.reference) continue;
    double margin = 2.0 * options.max_window_frames * scene->frame_period_s[c] + kSplineContextS;
    // A free rate may move the mapping along the recording (1000 ppm).
    if (options.free_rate)
      margin += 1e-3 * std::max(std::abs(ref_extent.first_time_s), std::abs(ref_extent.last_time_s));
    std::shared_ptr<const FittedCamera> fit;
    if (!loader->LoadFitted(c, MappedWindows(windows, maps[c], margin), &fit, error)) return false;
    Attach(scene, c, fit);
  }
  return true;
}

}  // namespace dltsync
