// 3D trajectories at the reference camera's frame times, once the offsets are
// known: at each reference frame time t, every marker seen (through its
// spline) by 2 or more cameras at their own times (t - offset_i) / rate_i is
// reconstructed by the normalised planes (dlt/reconstruct.h).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "dltsync/core/camera_source.h"
#include "dltsync/core/digitised.h"
#include "dltsync/core/dlt_types.h"
#include "dltsync/core/sync_types.h"
#include "dltsync/core/trajectory.h"
#include "dltsync/spline/track_spline.h"
#include "dltsync/spline/track_spline_cache.h"

namespace dltsync {

// Each track is interpolated by its TrackSpline (fitted with
// spline_options, as FindOffsets fits them) over its observations' instants
// (core/rolling_shutter.h, mappings[c].line_time_s), one marker at a time.
// The reference camera's frame times are its tracks' sample stamps. The cameras
// are read from a source (core/camera_source.h), in windows of window_s of the reference's recording (each camera read
// over the window's times on its own clock, and a second beyond), so that a long recording is never whole in memory:
// each window's samples go to sink, in (time, marker) order, windows in time order. A reference recording up to
// window_s long is one window, read whole. False when a read or the sink
// fails.
using TrajectorySink = std::function<bool(std::vector<TrajectorySample>&& samples, std::string* error)>;
// cache: when given, splines are taken from it where it holds them (the
// sync's, for the same tracks) and fitted with its options otherwise.
bool ReconstructTrajectories(const CameraSource& cameras, const TrackSplineOptions& spline_options,
                             const std::vector<Dlt>& dlts, const std::vector<ClockMapping>& mappings, int reference,
                             double window_s, const TrajectorySink& sink, std::string* error,
                             TrackSplineCache* cache = nullptr);

// Optional post-processing of the 3D trajectories with the same quintic
// splines: gaps of up to max_gap_frames reference frames are filled (the new
// samples marked filled), and with smooth the positions are replaced by a
// GCV-smoothed spline (otherwise the spline interpolates the points exactly).
// frame_times_s: the reference camera's frame times, ascending.
std::vector<TrajectorySample> FillAndSmooth(const std::vector<TrajectorySample>& samples,
                                            const std::vector<double>& frame_times_s, int max_gap_frames, bool smooth);

}  // namespace dltsync
