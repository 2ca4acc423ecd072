// 3D trajectories at the reference camera's frame times, once the offsets are
// known: at each reference frame time t, every marker seen (through its
// spline) by 2 or more cameras at their own times (t - offset_i) / rate_i is
// reconstructed by the normalised planes (dlt/reconstruct.h).
#pragma once

#include <vector>

#include "dltsync/core/digitised.h"
#include "dltsync/core/dlt_types.h"
#include "dltsync/core/trajectory.h"
#include "dltsync/spline/track_spline.h"

namespace dltsync {

struct ClockMapping {
  double offset_s = 0.0;  // t_ref = rate * t_cam + offset_s
  double rate = 1.0;
};

// splines as FitCameraSplines returns them. The reference camera's frame
// times are its tracks' sample times. Samples sorted by time, then marker.
std::vector<TrajectorySample> ReconstructTrajectories(const std::vector<CameraData>& cameras,
                                                      const std::vector<std::vector<TrackSpline>>& splines,
                                                      const std::vector<Dlt>& dlts,
                                                      const std::vector<ClockMapping>& mappings, int reference);

}  // namespace dltsync
