// Fast AprilTag digitisation of a video: once a tag is found it is searched
// for next where it is predicted to be (a region of interest around its
// constant-velocity prediction, at full resolution), and the whole frame is
// searched cheaply (coarser decimation) every full_frame_interval frames, or
// at once when a tracked tag is lost, for new and lost tags.
#pragma once

#include <map>
#include <memory>
#include <vector>

#include "dltsync/detect/apriltag_detector.h"

namespace dltsync {

struct TagTrackerOptions {
  AprilTagOptions detector;
  // Full-frame pass every this many frames (1: every frame, no tracking gain).
  int full_frame_interval = 20;
  // Decimation of the full-frame pass; region passes run at roi_decimate.
  // Regions at full resolution (1) measure centres better than at 2: on the
  // giant-circles sample, body tags 0.065 against 0.07-0.09 px RMS.
  float full_frame_decimate = 2.0f;
  float roi_decimate = 1.0f;
  // ROI half-width, in tag sizes, around the prediction (plus the motion).
  double roi_half_width_tags = 1.5;
  // Frames a tag may be missing before its track is dropped.
  int max_missing_frames = 5;
  // Search the whole frame at once when a tracked tag is lost (better
  // recall after fast motion, costs a pass per loss).
  bool full_pass_when_lost = true;
  bool tracking = true;  // false: a full-frame pass (at detector.quad_decimate) every frame
};

class TagTracker {
 public:
  explicit TagTracker(const TagTrackerOptions& options);
  bool ok() const { return detector_.ok(); }
  // The detections of the next frame, at time_s.
  std::vector<TagDetection> Process(const GrayView& image, double time_s);

  int full_frame_passes() const { return full_frame_passes_; }
  int roi_passes() const { return roi_passes_; }

 private:
  struct TrackState {
    Eigen::Vector2d centre, velocity_px_per_s;
    double size_px = 0.0, time_s = 0.0;
    int missing = 0;
  };
  struct Region {
    int u0, v0, u1, v1;  // inclusive-exclusive pixel box
  };
  TagTrackerOptions options_;
  AprilTagDetector detector_;  // the whole-frame passes, on every thread
  // Region passes: one single-threaded detector per worker, regions shared
  // out between them (small images gain nothing from libapriltag's pool).
  std::vector<std::unique_ptr<AprilTagDetector>> region_detectors_;
  std::map<int, TrackState> tracks_;
  int frame_ = 0;
  bool lost_since_full_pass_ = false;
  int full_frame_passes_ = 0, roi_passes_ = 0;
};

}  // namespace dltsync
