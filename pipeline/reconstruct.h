// The pipeline's reconstruction stage: every marker's 3D trajectory at the
// reference camera's frame times, once the clock mappings are known
// (sync/trajectories.h), read from the source window by window of the
// reference and spooled to disk (io/trajectory_spool.h), so that memory does
// not grow with the recording. Filling gaps and smoothing work on whole
// trajectories: with either, the points are held in memory.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "dltsync/core/camera_source.h"
#include "dltsync/core/dlt_types.h"
#include "dltsync/core/sync_types.h"
#include "dltsync/io/trajectory_spool.h"
#include "dltsync/spline/track_spline.h"
#include "dltsync/spline/track_spline_cache.h"

namespace dltsync {

struct ReconstructOptions {
  int reference = 0;  // index of the reference camera
  // Gaps of up to fill_gaps reference frames are filled by the splines
  // (marked filled); smooth replaces positions by GCV-smoothed splines.
  int fill_gaps = 0;
  bool smooth = false;
  // The reference recording is reconstructed in windows this long, s.
  double window_s = 60.0;
  TrackSplineOptions splines;  // as the sync fitted them
  // The sync's splines (SyncOptions::spline_cache), used where they fit the
  // same tracks instead of fitting them again; may be null.
  TrackSplineCache* spline_cache = nullptr;

  bool IsValid(size_t cameras, std::string* error) const;
};

// The reconstructed points, spooled or in memory, read by the writers.
class ReconstructedPoints {
 public:
  const TrajectorySequence& points() const { return *sequence_; }

 private:
  friend bool Reconstruct(const CameraSource&, const std::vector<Dlt>&, const std::vector<ClockMapping>&,
                          const ReconstructOptions&, ReconstructedPoints*, std::string*);
  TrajectorySpool spool_;
  std::vector<TrajectorySample> in_memory_;
  std::unique_ptr<TrajectoriesInMemory> filled_;
  const TrajectorySequence* sequence_ = &spool_;
};

// False when a read fails, or when no marker is seen by two cameras at once.
bool Reconstruct(const CameraSource& cameras, const std::vector<Dlt>& dlts, const std::vector<ClockMapping>& mappings,
                 const ReconstructOptions& options, ReconstructedPoints* out, std::string* error);

}  // namespace dltsync
