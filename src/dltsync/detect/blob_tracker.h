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
// more than max_missing_frames ends. A track's first step (its second
// observation, taken within first_gate_px, with no velocity to predict by)
// stands only once the track's next match confirms it: a blob within the
// gate of the constant-velocity prediction it gives, in the next frame or
// after frames missed. If the track ends first, the step was another
// marker's blob (a fast marker hidden as another comes into view beside
// it) and that observation is dropped. So the frames are given back late
// (Process: at most max_missing_frames + 2 frames), the rest by Finish. An
// identity is kept through short occlusions and never guessed: where it
// cannot be told, a track ends and a new name begins.
// Names: from first-frame positions (name and image position in the first frame,
// matched to the first frame's blobs within gate_px; blobs matching no name
// are not followed), or, without one, "blob1", "blob2", ... in order of
// first appearance (top to bottom, then left to right, within a frame).
// Units: pixels, seconds.
#pragma once

#include <Eigen/Core>
#include <deque>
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

// One frame's named blobs; serial counts the frames given to Process from 0.
struct BlobFrame {
  int serial = 0;
  std::vector<TrackedBlob> blobs;
};

class BlobTracker {
 public:
  explicit BlobTracker(const BlobTrackerOptions& options);
  // Takes the next frame, at time_s; gives back, in order, the frames whose
  // first steps are all confirmed or dropped.
  std::vector<BlobFrame> Process(const GrayView& image, double time_s);
  // At the end: the frames still held, their unconfirmed first steps dropped.
  std::vector<BlobFrame> Finish();

 private:
  struct Track {
    int id = 0;  // for the frame held back
    std::string name;
    Eigen::Vector2d last, previous;
    double last_t = 0.0, previous_t = 0.0;
    int observations = 0, missing = 0;
    double mean_area = 0.0;
    Eigen::Vector2d Predict(double t) const;
  };
  // A row of a frame held back, by its track; first_step: the track's
  // second observation, not yet confirmed.
  struct HeldRow {
    int track_id = 0;
    bool first_step = false;
    TrackedBlob row;
  };
  struct HeldFrame {
    int serial = 0;
    std::vector<HeldRow> rows;
  };
  // Matches the frame's blobs to the tracks; the rows of the frame.
  std::vector<HeldRow> Match(const GrayView& image, double time_s);
  static BlobFrame Release(HeldFrame* f);
  BlobTrackerOptions options_;
  std::vector<Track> tracks_;
  int next_number_ = 1, next_id_ = 0;
  int serial_ = 0;              // frames matched so far
  std::deque<HeldFrame> held_;  // in order, the oldest first
};

}  // namespace dltsync
