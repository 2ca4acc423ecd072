#include "dltsync/spline/track_spline_cache.h"

namespace dltsync {

TrackSplineCache::Key TrackSplineCache::KeyOf(int camera, const Track& track) {
  if (track.samples.empty()) return {camera, track.marker, 0, 0, 0, 0.0, 0.0, 0.0};
  const TrackSample &a = track.samples.front(), &b = track.samples.back();
  double time_sum = 0.0;  // the same track at other instants (another line time) is another track
  for (const TrackSample& s : track.samples) time_sum += s.time_s;
  return {camera, track.marker, track.samples.size(), a.frame, b.frame, a.time_s, b.time_s, time_sum};
}

TrackSpline TrackSplineCache::FitOrFind(int camera, const Track& track, bool keep) {
  const Key key = KeyOf(camera, track);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = splines_.find(key);
    if (it != splines_.end()) {
      ++hits_;
      return it->second;
    }
  }
  TrackSpline fitted = TrackSpline::Fit(track, options_);
  if (keep) {
    std::lock_guard<std::mutex> lock(mutex_);
    splines_.emplace(key, fitted);
  }
  return fitted;
}

size_t TrackSplineCache::hits() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return hits_;
}

size_t TrackSplineCache::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return splines_.size();
}

}  // namespace dltsync
