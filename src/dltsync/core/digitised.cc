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

bool FrameExtent(const std::string& name, std::vector<std::pair<int, double>> frames, CameraData* camera,
                 DigitisedIssues* issues, std::string* error) {
  if (frames.empty()) {
    *error = name + ": no digitised rows";
    return false;
  }
  // Frame times must agree between rows of one frame and increase with frame.
  std::stable_sort(frames.begin(), frames.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  size_t distinct = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (distinct > 0 && frames[distinct - 1].first == frames[i].first) {
      if (std::abs(frames[distinct - 1].second - frames[i].second) > 1e-7) {
        std::ostringstream os;
        os << name << ": frame " << frames[i].first << " has two different times (" << frames[distinct - 1].second
           << " and " << frames[i].second << " s)";
        *error = os.str();
        return false;
      }
      continue;
    }
    frames[distinct++] = frames[i];
  }
  frames.resize(distinct);
  std::vector<double> steps_s;
  for (size_t i = 1; i < frames.size(); ++i) {
    const double step = frames[i].second - frames[i - 1].second;
    if (step <= 0.0) issues->non_monotonic_frames.push_back(frames[i].first);
    // Only steps between consecutive frame indices measure the frame period.
    if (frames[i].first == frames[i - 1].first + 1 && step > 0.0) steps_s.push_back(step);
  }
  if (!issues->non_monotonic_frames.empty()) {
    std::ostringstream os;
    os << name << ": time_s does not increase with frame at frame " << issues->non_monotonic_frames.front() << " ("
       << issues->non_monotonic_frames.size() << " such frames)";
    *error = os.str();
    return false;
  }
  camera->first_time_s = frames.front().second;
  camera->last_time_s = frames.back().second;
  if (!steps_s.empty()) {
    std::nth_element(steps_s.begin(), steps_s.begin() + steps_s.size() / 2, steps_s.end());
    camera->frame_period_s = steps_s[steps_s.size() / 2];
  }
  return true;
}

void CameraDataBuilder::Add(int frame, double time_s, const std::string& marker, double u_px, double v_px,
                            double weight) {
  if (frame_times_.empty() || frame_times_.back().first != frame || frame_times_.back().second != time_s)
    frame_times_.emplace_back(frame, time_s);
  tracks_[marker].push_back(
      {.frame = frame, .weight = static_cast<float>(weight), .time_s = time_s, .u_px = u_px, .v_px = v_px});
}

bool CameraDataBuilder::Finish(const std::string& name, CameraData* camera, DigitisedIssues* issues,
                               std::string* error) {
  *camera = CameraData{};
  *issues = DigitisedIssues{};
  camera->name = name;
  std::vector<std::pair<int, double>> frames = std::move(frame_times_);
  std::map<std::string, std::vector<TrackSample>> tracks = std::move(tracks_);
  frame_times_.clear();
  tracks_.clear();
  if (!FrameExtent(name, std::move(frames), camera, issues, error)) return false;
  // Each track in frame order; a marker with several rows in one frame is
  // left out of that frame.
  for (auto& [marker, samples] : tracks) {
    const auto by_frame = [](const TrackSample& a, const TrackSample& b) { return a.frame < b.frame; };
    if (!std::is_sorted(samples.begin(), samples.end(), by_frame))
      std::stable_sort(samples.begin(), samples.end(), by_frame);
    size_t kept = 0;
    for (size_t i = 0; i < samples.size();) {
      size_t j = i + 1;
      while (j < samples.size() && samples[j].frame == samples[i].frame) ++j;
      if (j - i > 1)
        issues->duplicates.emplace_back(marker, samples[i].frame);
      else
        samples[kept++] = samples[i];
      i = j;
    }
    samples.resize(kept);
    samples.shrink_to_fit();
    if (!samples.empty()) camera->tracks.push_back({marker, std::move(samples)});
  }
  return true;
}

bool BuildCameraData(const std::string& name, const std::vector<DigitisedRow>& rows, CameraData* camera,
                     DigitisedIssues* issues, std::string* error) {
  CameraDataBuilder builder;
  for (const DigitisedRow& row : rows) builder.Add(row);
  return builder.Finish(name, camera, issues, error);
}

void RepeatedMarkers::Add(const std::string& marker, int frame, int rows) {
  Seen& s = markers_[marker];
  if (s.frames++ == 0) s.first_frame = frame;
  s.most = std::max(s.most, rows);
}

void RepeatedMarkers::AddFrame(int frame, const std::vector<std::string>& markers_of_rows) {
  std::map<std::string, int> count;
  for (const std::string& m : markers_of_rows) ++count[m];
  for (const auto& [marker, rows] : count)
    if (rows > 1) Add(marker, frame, rows);
}

std::vector<std::string> RepeatedMarkers::Lines() const {
  std::vector<std::string> lines;
  for (const auto& [marker, s] : markers_)
    lines.push_back(marker + ": " +
                    (s.frames == 1
                         ? std::to_string(s.most) + " rows in frame " + std::to_string(s.first_frame)
                         : "several rows in " + std::to_string(s.frames) + " frames (first " +
                               std::to_string(s.first_frame) + ", at most " + std::to_string(s.most) + " in one)") +
                    "; left out of those frames by calibrate, sync, reconstruct and run");
  return lines;
}

}  // namespace dltsync
