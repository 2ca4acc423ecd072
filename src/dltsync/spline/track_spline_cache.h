// Splines already fitted, kept for a later stage instead of fitting the same
// track again: in `run`, the splines the sync fitted to each moving marker
// feed the reconstruction. A spline is found only for exactly the track it
// was fitted to (same camera, marker, sample count, first and last frame and
// time, sum of times) with the cache's options, so what a stage gets from the cache is
// what it would have fitted itself. Thread-safe. Memory: one TrackSpline per
// track inserted (a few kB each); stages insert only whole recordings'
// tracks, never the parts of a long one.
#pragma once

#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>

#include "dltsync/spline/track_spline.h"

namespace dltsync {

class TrackSplineCache {
 public:
  explicit TrackSplineCache(const TrackSplineOptions& options) : options_(options) {}
  const TrackSplineOptions& options() const { return options_; }
  // The cached spline of camera's track, or fitted now (and cached when
  // keep).
  TrackSpline FitOrFind(int camera, const Track& track, bool keep);
  size_t hits() const;
  size_t size() const;

 private:
  using Key = std::tuple<int, std::string, size_t, int, int, double, double, double>;
  static Key KeyOf(int camera, const Track& track);
  TrackSplineOptions options_;
  mutable std::mutex mutex_;
  std::map<Key, TrackSpline> splines_;
  size_t hits_ = 0;
};

}  // namespace dltsync
