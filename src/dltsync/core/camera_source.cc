#include "dltsync/core/camera_source.h"

#include <algorithm>
#include <limits>

namespace dltsync {

std::vector<TimeInterval> MergeIntervals(std::vector<TimeInterval> intervals) {
  std::sort(intervals.begin(), intervals.end(),
            [](const TimeInterval& a, const TimeInterval& b) { return a.begin_s < b.begin_s; });
  std::vector<TimeInterval> merged;
  for (const TimeInterval& i : intervals) {
    if (!(i.begin_s <= i.end_s)) continue;
    if (!merged.empty() && i.begin_s <= merged.back().end_s)
      merged.back().end_s = std::max(merged.back().end_s, i.end_s);
    else
      merged.push_back(i);
  }
  return merged;
}

bool CameraSource::LoadWhole(size_t camera, std::shared_ptr<const CameraData>* out, std::string* error) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  return Load(camera, {{-kInf, kInf}}, nullptr, out, error);
}

CameraData ExtentOf(const CameraData& camera) {
  CameraData extent;
  extent.name = camera.name;
  extent.first_time_s = camera.first_time_s;
  extent.last_time_s = camera.last_time_s;
  extent.frame_period_s = camera.frame_period_s;
  for (const Track& t : camera.tracks) extent.tracks.push_back({t.marker, {}});
  return extent;
}

CamerasInMemory::CamerasInMemory(const std::vector<CameraData>& cameras) : cameras_(cameras) {
  for (const CameraData& c : cameras) extents_.push_back(ExtentOf(c));
}

bool CamerasInMemory::Load(size_t camera, const std::vector<TimeInterval>& intervals,
                           const std::set<std::string>* markers, std::shared_ptr<const CameraData>* out,
                           std::string*) const {
  const CameraData& whole = cameras_[camera];
  const std::vector<TimeInterval> merged = MergeIntervals(intervals);
  if (markers == nullptr && merged.size() == 1 && merged[0].begin_s <= whole.first_time_s &&
      merged[0].end_s >= whole.last_time_s) {
    *out = std::shared_ptr<const CameraData>(&whole, [](const CameraData*) {});  // shared, not owned
    return true;
  }
  auto part = std::make_shared<CameraData>(ExtentOf(whole));
  part->tracks.clear();
  for (const Track& t : whole.tracks) {
    if (markers != nullptr && !markers->count(t.marker)) continue;
    Track kept{t.marker, {}};
    for (const TimeInterval& i : merged) {
      auto from = std::lower_bound(t.samples.begin(), t.samples.end(), i.begin_s,
                                   [](const TrackSample& s, double x) { return s.time_s < x; });
      auto to =
          std::upper_bound(from, t.samples.end(), i.end_s, [](double x, const TrackSample& s) { return x < s.time_s; });
      kept.samples.insert(kept.samples.end(), from, to);
    }
    if (!kept.samples.empty()) part->tracks.push_back(std::move(kept));
  }
  *out = std::move(part);
  return true;
}

bool CamerasInMemory::SampleTimesIn(size_t camera, double begin_s, double end_s, double* first_s,
                                    double* last_s) const {
  bool any = false;
  for (const Track& t : cameras_[camera].tracks) {
    auto from = std::lower_bound(t.samples.begin(), t.samples.end(), begin_s,
                                 [](const TrackSample& s, double x) { return s.time_s < x; });
    auto to =
        std::upper_bound(from, t.samples.end(), end_s, [](double x, const TrackSample& s) { return x < s.time_s; });
    if (from == to) continue;
    *first_s = any ? std::min(*first_s, from->time_s) : from->time_s;
    *last_s = any ? std::max(*last_s, (to - 1)->time_s) : (to - 1)->time_s;
    any = true;
  }
  return any;
}

CamerasWithin::CamerasWithin(const CameraSource& base, std::vector<TimeInterval> within)
    : base_(base), within_(std::move(within)) {
  for (size_t c = 0; c < base.size(); ++c) {
    CameraData extent = base.Extent(c);
    // No sample inside: an empty extent (first after last).
    extent.first_time_s = within_[c].end_s;
    extent.last_time_s = within_[c].begin_s;
    base.SampleTimesIn(c, within_[c].begin_s, within_[c].end_s, &extent.first_time_s, &extent.last_time_s);
    extents_.push_back(std::move(extent));
  }
}

bool CamerasWithin::Load(size_t camera, const std::vector<TimeInterval>& intervals,
                         const std::set<std::string>* markers, std::shared_ptr<const CameraData>* out,
                         std::string* error) const {
  std::vector<TimeInterval> inside;
  for (const TimeInterval& i : intervals)
    inside.push_back({std::max(i.begin_s, within_[camera].begin_s), std::min(i.end_s, within_[camera].end_s)});
  std::shared_ptr<const CameraData> data;
  if (!base_.Load(camera, inside, markers, &data, error)) return false;
  // The extent of this window, not of the whole recording.
  auto part = std::make_shared<CameraData>(*data);
  part->first_time_s = extents_[camera].first_time_s;
  part->last_time_s = extents_[camera].last_time_s;
  *out = std::move(part);
  return true;
}

bool CamerasWithin::SampleTimesIn(size_t camera, double begin_s, double end_s, double* first_s, double* last_s) const {
  return base_.SampleTimesIn(camera, std::max(begin_s, within_[camera].begin_s), std::min(end_s, within_[camera].end_s),
                             first_s, last_s);
}

}  // namespace dltsync
