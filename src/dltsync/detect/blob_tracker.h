// Blob markers followed frame to frame, by prediction and optimal assignment.
//
// Each track predicts its next position at constant velocity from its last
// two observations (times from the frames' timestamps), p = p1 + (p1 - p0)
// (t - t1) / (t1 - t0). Every frame, tracks and blobs are matched by
// minimum summed squared distance between prediction and blob (Hungarian
// method, detect/assignment.h), a pair allowed only within the gate,
//     gate = gate_px + gate_speed_fraction |p - p1|
// for a track seen in the previous frame, gate_px + gate_growth_px missing
// for one that has missed frames (its prediction has drifted with the
// motion's acceleration: it may only take back a blob close by),
// first_gate_px while a track has one observation and no velocity yet, and
// gate_px for named first-frame positions;
// and only if the blob is not much larger than the track's blobs so far
// (max_area_ratio: two markers merged into one blob belong to neither); a
// blob that large against the frame's median starts no track either.
// A track that has missed frames takes a blob back only when the next
// nearest is reacquire_distance_ratio times farther; a track missing for
// more than max_missing_frames ends. So an identity is kept through short
// occlusions and never guessed: where it cannot be told, a track ends and a
// new name begins.
// Names: from first-frame positions (name and image position in the first frame,
// matched to the first frame's blobs within gate_px; blobs matching no name
// are not followed), or, without one, "blob1", "blob2", ... in order of
// first appearance (top to bottom, then left to right, within a frame).
// Units: pixels, seconds.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "dltsync/detect/blob_detector.h"

namespace dltsync {

struct NamedStart {
  std::string name;
  Eigen::Vector2d uv_px;  // in the first frame
};

struct BlobTrackerOptions {
  BlobOptions blobs;
  double gate_px = 8.0;
  double gate_speed_fraction = 0.3;
  double gate_growth_px = 3.0;
  double first_gate_px = 40.0;
  double max_area_ratio = 1.6;
  double reacquire_distance_ratio = 2.0;
  int max_missing_frames = 5;
  std::vector<NamedStart> names;  // empty: blob1, blob2, ...
};

struct TrackedBlob {
  std::string name;
  Blob blob;
};

class BlobTracker {
 public:
  explicit BlobTracker(const BlobTrackerOptions& options);
  // The named blobs of the next frame, at time_s.
  std::vector<TrackedBlob> Process(const GrayView& image, double time_s);

 private:
  struct Track {
    std::string name;
    Eigen::Vector2d last, previous;
    double last_t = 0.0, previous_t = 0.0;
    int observations = 0, missing = 0;
    double mean_area = 0.0;
    Eigen::Vector2d Predict(double t) const;
  };
  BlobTrackerOptions options_;
  std::vector<Track> tracks_;
  bool first_frame_ = true;
  int next_number_ = 1;
};

}  // namespace dltsync
