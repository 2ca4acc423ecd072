#include "dltsync/core/rolling_shutter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "dltsync/core/check.h"

namespace dltsync {
namespace {

bool InAny(const std::vector<TimeInterval>& merged, double t) {
  auto it =
      std::upper_bound(merged.begin(), merged.end(), t, [](double x, const TimeInterval& i) { return x < i.begin_s; });
  return it != merged.begin() && t <= std::prev(it)->end_s;
}

// The track's samples at their instants, those in `within` (if given)
// kept; false when a shift reaches a frame period or puts two samples out
// of order.
bool TrackToInstants(const Track& track, double line_time_s, double period_s, const std::vector<TimeInterval>* within,
                     Track* out) {
  out->marker = track.marker;
  double previous = -std::numeric_limits<double>::infinity();
  for (const TrackSample& s : track.samples) {
    TrackSample moved = s;
    moved.time_s = ObservationInstant(s.time_s, s.v_px, line_time_s);
    if (std::abs(moved.time_s - s.time_s) >= period_s || moved.time_s <= previous) return false;
    previous = moved.time_s;
    if (!within || InAny(*within, moved.time_s)) out->samples.push_back(moved);
  }
  return true;
}

std::vector<double> LineTimes(const std::vector<ClockMapping>& mappings) {
  std::vector<double> line_times;
  for (const ClockMapping& m : mappings) line_times.push_back(m.line_time_s);
  return line_times;
}

}  // namespace

bool ToInstants(const CameraData& stamped, double line_time_s, const std::vector<TimeInterval>* within, CameraData* out,
                std::string* error) {
  *out = ExtentOf(stamped);
  out->tracks.clear();
  for (const Track& t : stamped.tracks) {
    Track moved;
    if (!TrackToInstants(t, line_time_s, stamped.frame_period_s, within, &moved)) {
      std::ostringstream os;
      os << stamped.name << ": a line time of " << line_time_s << " s a row puts marker " << t.marker
         << "'s observations a frame (" << stamped.frame_period_s << " s) or more from their stamps, or out of "
         << "order; give the line time in seconds per row (the readout time over the rows)";
      *error = os.str();
      return false;
    }
    if (!moved.samples.empty()) out->tracks.push_back(std::move(moved));
  }
  return true;
}

RollingShutterCameras::RollingShutterCameras(const CameraSource& base, std::vector<double> line_times_s)
    : base_(base), line_times_s_(std::move(line_times_s)) {
  DLTSYNC_CHECK(line_times_s_.size() == base.size())
      << line_times_s_.size() << " line times for " << base.size() << " cameras";
}

RollingShutterCameras::RollingShutterCameras(const CameraSource& base, const std::vector<ClockMapping>& mappings)
    : RollingShutterCameras(base, LineTimes(mappings)) {}

bool RollingShutterCameras::Load(size_t camera, const std::vector<TimeInterval>& intervals,
                                 const std::set<std::string>* markers, std::shared_ptr<const CameraData>* out,
                                 std::string* error) const {
  const double line_time = line_times_s_[camera];
  if (line_time == 0.0) return base_.Load(camera, intervals, markers, out, error);
  // A sample seen inside an interval was stamped within a frame of it.
  const double period = base_.Extent(camera).frame_period_s;
  std::vector<TimeInterval> widened;
  for (const TimeInterval& i : intervals) widened.push_back({i.begin_s - period, i.end_s + period});
  std::shared_ptr<const CameraData> stamped;
  if (!base_.Load(camera, widened, markers, &stamped, error)) return false;
  const std::vector<TimeInterval> merged = MergeIntervals(intervals);
  auto part = std::make_shared<CameraData>();
  if (!ToInstants(*stamped, line_time, &merged, part.get(), error)) return false;
  *out = std::move(part);
  return true;
}

bool RollingShutterCameras::SampleTimesIn(size_t camera, double begin_s, double end_s, double* first_s,
                                          double* last_s) const {
  if (line_times_s_[camera] == 0.0) return base_.SampleTimesIn(camera, begin_s, end_s, first_s, last_s);
  std::shared_ptr<const CameraData> data;
  std::string error;
  if (!Load(camera, {{begin_s, end_s}}, nullptr, &data, &error)) return false;
  bool any = false;
  for (const Track& t : data->tracks) {
    if (t.samples.empty()) continue;
    *first_s = any ? std::min(*first_s, t.samples.front().time_s) : t.samples.front().time_s;
    *last_s = any ? std::max(*last_s, t.samples.back().time_s) : t.samples.back().time_s;
    any = true;
  }
  return any;
}

}  // namespace dltsync
