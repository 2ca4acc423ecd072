// Rolling shutters: the rows of a frame are read out one after another, so
// each observation has its own instant. With the camera's line time l (s per
// row, on its own clock), an observation at image row v (px, in the
// interface's convention: 0 at the centre of the top row, down positive) of
// a frame (or field) stamped t was taken at
//   t_obs = t + l * v,
// that is, a frame's timestamp is the instant its first row is exposed (as
// phones' capture APIs stamp it). A readout of the whole frame takes
// l * (height - 1); l = 0 is a global shutter. Interlaced fields keep their
// own stamps (half a frame apart) and v stays the frame's row, so the two
// models combine.
//
// RollingShutterCameras gives a source's samples at their observation
// instants: every later stage (splines, offset search, reconstruction)
// then works in instants without knowing about rows.
#pragma once

#include <string>
#include <vector>

#include "dltsync/core/camera_source.h"
#include "dltsync/core/sync_types.h"

namespace dltsync {

inline double ObservationInstant(double frame_time_s, double v_px, double line_time_s) {
  return frame_time_s + line_time_s * v_px;
}

// The camera's tracks with sample times moved to their instants (the
// extent kept), only the samples whose instant lies in one of `within`
// (merged intervals, MergeIntervals) when it is given. False, naming the
// camera, where l * v reaches the camera's frame period or puts two samples
// out of order (a readout longer than a frame: l is then not in seconds per
// row).
bool ToInstants(const CameraData& stamped, double line_time_s, const std::vector<TimeInterval>* within, CameraData* out,
                std::string* error);

// The cameras of `base` (which must outlive it) with sample times moved to
// their observation instants; line_times_s[c] is camera c's l (one per
// camera). Loads fail where ToInstants does. The extents are base's: first
// and last instants lie within one frame period of them.
class RollingShutterCameras : public CameraSource {
 public:
  RollingShutterCameras(const CameraSource& base, std::vector<double> line_times_s);
  // Each camera's line time from its mapping (one per camera).
  RollingShutterCameras(const CameraSource& base, const std::vector<ClockMapping>& mappings);
  size_t size() const override { return base_.size(); }
  const CameraData& Extent(size_t camera) const override { return base_.Extent(camera); }
  bool Load(size_t camera, const std::vector<TimeInterval>& intervals, const std::set<std::string>* markers,
            std::shared_ptr<const CameraData>* out, std::string* error) const override;
  bool SampleTimesIn(size_t camera, double begin_s, double end_s, double* first_s, double* last_s) const override;

 private:
  const CameraSource& base_;
  std::vector<double> line_times_s_;
};

}  // namespace dltsync
