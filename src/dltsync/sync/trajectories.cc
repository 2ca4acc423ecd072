#include "dltsync/sync/trajectories.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "dltsync/dlt/reconstruct.h"

namespace dltsync {

std::vector<TrajectorySample> ReconstructTrajectories(const std::vector<CameraData>& cameras,
                                                      const std::vector<std::vector<TrackSpline>>& splines,
                                                      const std::vector<Dlt>& dlts,
                                                      const std::vector<ClockMapping>& mappings, int reference) {
  std::vector<TrajectorySample> out;
  // marker -> (camera -> spline)
  std::map<std::string, std::vector<std::pair<int, const TrackSpline*>>> by_marker;
  for (size_t c = 0; c < cameras.size(); ++c)
    for (size_t k = 0; k < cameras[c].tracks.size(); ++k)
      by_marker[cameras[c].tracks[k].marker].emplace_back(static_cast<int>(c), &splines[c][k]);
  std::vector<CameraObservation> obs;
  for (const Track& track : cameras[reference].tracks) {
    const auto& cams = by_marker[track.marker];
    for (const TrackSample& s : track.samples) {
      obs.clear();
      for (const auto& [c, spline] : cams) {
        const double t = (s.time_s - mappings[c].offset_s) / mappings[c].rate;
        double u, v;
        if (spline->Evaluate(t, &u, &v)) obs.push_back({&dlts[c], u, v});
      }
      if (obs.size() < 2) continue;
      const PointReconstruction r = ReconstructPoint(obs);
      if (!r.ok) continue;
      out.push_back({s.time_s, track.marker, r.point_in_world, r.rms_distance, static_cast<int>(obs.size())});
    }
  }
  std::sort(out.begin(), out.end(), [](const TrajectorySample& a, const TrajectorySample& b) {
    return a.time_s != b.time_s ? a.time_s < b.time_s : a.marker < b.marker;
  });
  return out;
}

}  // namespace dltsync
