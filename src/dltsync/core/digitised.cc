#include "dltsync/core/digitised.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace dltsync {

const Track* CameraData::Find(const std::string& marker) const {
  auto it = std::lower_bound(tracks.begin(), tracks.end(), marker,
                             [](const Track& t, const std::string& m) { return t.marker < m; });
  return (it != tracks.end() && it->marker == marker) ? &*it : nullptr;
}

bool BuildCameraData(const std::string& name, const std::vector<DigitisedRow>& rows, CameraData* camera,
                     DigitisedIssues* issues, std::string* error) {
  *camera = CameraData{};
  *issues = DigitisedIssues{};
  camera->name = name;
  if (rows.empty()) {
    *error = name + ": no digitised rows";
    return false;
  }

  // Frame times must agree between rows of one frame and increase with frame.
  std::map<int, double> frame_time_s;
  for (const DigitisedRow& row : rows) {
    auto [it, inserted] = frame_time_s.emplace(row.frame, row.time_s);
    if (!inserted && std::abs(it->second - row.time_s) > 1e-7) {
      std::ostringstream os;
      os << name << ": frame " << row.frame << " has two different times (" << it->second << " and " << row.time_s
         << " s)";
      *error = os.str();
      return false;
    }
  }
  std::vector<double> steps_s;
  for (auto it = std::next(frame_time_s.begin()); it != frame_time_s.end(); ++it) {
    const double step = it->second - std::prev(it)->second;
    if (step <= 0.0) issues->non_monotonic_frames.push_back(it->first);
    // Only steps between consecutive frame indices measure the frame period.
    if (it->first == std::prev(it)->first + 1 && step > 0.0) steps_s.push_back(step);
  }
  if (!issues->non_monotonic_frames.empty()) {
    std::ostringstream os;
    os << name << ": time_s does not increase with frame at frame " << issues->non_monotonic_frames.front() << " ("
       << issues->non_monotonic_frames.size() << " such frames)";
    *error = os.str();
    return false;
  }
  camera->first_time_s = frame_time_s.begin()->second;
  camera->last_time_s = frame_time_s.rbegin()->second;
  if (!steps_s.empty()) {
    std::nth_element(steps_s.begin(), steps_s.begin() + steps_s.size() / 2, steps_s.end());
    camera->frame_period_s = steps_s[steps_s.size() / 2];
  }

  std::map<std::string, std::map<int, std::vector<const DigitisedRow*>>> by_marker;
  for (const DigitisedRow& row : rows) by_marker[row.marker][row.frame].push_back(&row);
  for (const auto& [marker, frames] : by_marker) {
    Track track;
    track.marker = marker;
    for (const auto& [frame, frame_rows] : frames) {
      if (frame_rows.size() > 1) {
        issues->duplicates.emplace_back(marker, frame);
        continue;
      }
      const DigitisedRow& r = *frame_rows.front();
      track.samples.push_back({r.frame, r.time_s, r.u_px, r.v_px});
    }
    if (!track.samples.empty()) camera->tracks.push_back(std::move(track));
  }
  return true;
}

}  // namespace dltsync
