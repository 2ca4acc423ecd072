#include "pipeline/reconstruct.h"

#include <algorithm>

#include "dltsync/sync/trajectories.h"

namespace dltsync {
namespace {

// The times of the camera's frames that have a sample, ascending.
std::vector<double> FrameTimesOf(const CameraData& camera) {
  std::vector<double> times;
  for (const Track& t : camera.tracks)
    for (const TrackSample& s : t.samples) times.push_back(s.time_s);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  return times;
}

}  // namespace

bool ReconstructOptions::IsValid(size_t cameras, std::string* error) const {
  if (reference < 0 || static_cast<size_t>(reference) >= cameras) {
    *error =
        "reference camera " + std::to_string(reference + 1) + ": there are " + std::to_string(cameras) + " cameras";
    return false;
  }
  if (fill_gaps < 0 || !(window_s > 0)) {
    *error = "fill_gaps must be >= 0 and the window > 0 s";
    return false;
  }
  return true;
}

bool Reconstruct(const CameraSource& cameras, const std::vector<Dlt>& dlts, const std::vector<ClockMapping>& mappings,
                 const ReconstructOptions& options, ReconstructedPoints* out, std::string* error) {
  if (!options.IsValid(cameras.size(), error)) return false;
  if (dlts.size() != cameras.size() || mappings.size() != cameras.size()) {
    *error = std::to_string(cameras.size()) + " cameras, " + std::to_string(dlts.size()) + " DLTs and " +
             std::to_string(mappings.size()) + " clock mappings";
    return false;
  }
  const bool whole = options.fill_gaps > 0 || options.smooth;
  if (!whole && !out->spool_.Open(error)) return false;
  const bool ok = ReconstructTrajectories(
      cameras, options.splines, dlts, mappings, options.reference, options.window_s,
      [&](std::vector<TrajectorySample>&& window, std::string* e) {
        if (!whole) return out->spool_.Append(window, e);
        out->in_memory_.insert(out->in_memory_.end(), window.begin(), window.end());
        return true;
      },
      error, options.spline_cache);
  if (!ok) return false;
  if (whole) {
    std::shared_ptr<const CameraData> ref;
    if (!cameras.LoadWhole(options.reference, &ref, error)) return false;
    out->in_memory_ = FillAndSmooth(out->in_memory_, FrameTimesOf(*ref), options.fill_gaps, options.smooth);
    out->filled_ = std::make_unique<TrajectoriesInMemory>(out->in_memory_);
    out->sequence_ = out->filled_.get();
  } else {
    out->sequence_ = &out->spool_;
  }
  if (out->points().size() == 0) {
    *error = "no marker is seen by 2 or more cameras at the same instant";
    return false;
  }
  return true;
}

}  // namespace dltsync
