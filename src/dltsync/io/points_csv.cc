#include "dltsync/io/points_csv.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "dltsync/io/json_file.h"

namespace dltsync {

bool WritePointsCsv(const TrajectorySequence& samples, const TextSink& sink, std::string* error) {
  // A filled column only when gaps were filled: the interface's six columns otherwise.
  const bool any_filled = samples.any_filled();
  PieceWriter out(sink);
  std::string& text = out.text();
  text = any_filled ? "time_s,marker,x,y,z,rms_distance,filled\n" : "time_s,marker,x,y,z,rms_distance\n";
  char buffer[160];
  return samples.ForEach(
             [&](const TrajectorySample& s) {
               std::snprintf(buffer, sizeof buffer, "%.9f,", s.time_s);
               text += buffer;
               text += s.marker;
               std::snprintf(buffer, sizeof buffer, ",%.6f,%.6f,%.6f,", s.point_in_world.x(), s.point_in_world.y(),
                             s.point_in_world.z());
               text += buffer;
               if (std::isfinite(s.rms_distance)) {
                 std::snprintf(buffer, sizeof buffer, "%.6f", s.rms_distance);
                 text += buffer;
               }
               text += any_filled ? (s.filled ? ",1\n" : ",0\n") : "\n";
               return out.Flush(error);
             },
             error) &&
         out.Finish(error);
}

bool WriteTrc(const TrajectorySequence& samples, double frame_rate_hz, const std::string& units,
              const std::string& file_name, const std::map<std::string, std::string>& labels, const TextSink& sink,
              std::string* error) {
  const std::vector<std::string>& markers = samples.markers();
  const size_t frames = samples.frames();
  PieceWriter writer(sink);
  std::string& out = writer.text();
  char buffer[256];
  out += "PathFileType\t4\t(X/Y/Z)\t" + file_name + "\n";
  out += "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
  std::snprintf(buffer, sizeof buffer, "%.6g\t%.6g\t%zu\t%zu\t%s\t%.6g\t1\t%zu\n", frame_rate_hz, frame_rate_hz, frames,
                markers.size(), units.c_str(), frame_rate_hz, frames);
  out += buffer;
  out += "Frame#\tTime";
  for (const auto& m : markers) {
    const auto label = labels.find(m);
    out += "\t" + (label == labels.end() ? m : label->second) + "\t\t";
  }
  out += "\n\t";
  for (size_t i = 0; i < markers.size(); ++i) {
    std::snprintf(buffer, sizeof buffer, "\tX%zu\tY%zu\tZ%zu", i + 1, i + 1, i + 1);
    out += buffer;
  }
  out += "\n\n";
  int frame = 1;
  return ForEachFrame(
             samples,
             [&](double time, const std::vector<const TrajectorySample*>& row) {
               std::snprintf(buffer, sizeof buffer, "%d\t%.6f", frame++, time);
               out += buffer;
               for (const TrajectorySample* s : row) {
                 if (s != nullptr) {
                   const auto& p = s->point_in_world;
                   std::snprintf(buffer, sizeof buffer, "\t%.6f\t%.6f\t%.6f", p.x(), p.y(), p.z());
                   out += buffer;
                 } else {
                   out += "\t\t\t";
                 }
               }
               out += "\n";
               return writer.Flush(error);
             },
             error) &&
         writer.Finish(error);
}

}  // namespace dltsync

namespace dltsync {

namespace {

// A segment's end: a marker's name, or its label.
bool MarkerOf(const MarkerSet& set, const std::string& end, std::string* marker) {
  if (set.labels.count(end)) {
    *marker = end;
    return true;
  }
  for (const auto& [m, label] : set.labels)
    if (label == end) {
      *marker = m;
      return true;
    }
  return false;
}

bool ReadSegments(const std::string& path, const nlohmann::json& segments, MarkerSet* set, std::string* error) {
  const std::string form = path + ": \"segments\" must be a list of pairs of labels, [[\"l_knee\", \"l_ankle\"], ...]";
  if (!segments.is_array()) {
    *error = form;
    return false;
  }
  for (const auto& pair : segments) {
    if (!pair.is_array() || pair.size() != 2 || !pair[0].is_string() || !pair[1].is_string()) {
      *error = form;
      return false;
    }
    std::string a, b;
    for (const auto& [end, marker] : {std::pair{pair[0].get<std::string>(), &a}, {pair[1].get<std::string>(), &b}})
      if (!MarkerOf(*set, end, marker)) {
        *error = path + ": segment end \"" + end + "\" is neither a marker nor a label of this set";
        return false;
      }
    set->segments.emplace_back(a, b);
  }
  return true;
}

}  // namespace

bool ReadMarkerSet(const std::string& path, MarkerSet* set, std::string* error) {
  *set = MarkerSet{};
  nlohmann::json j;
  if (!ReadJsonFile(path, &j, error)) return false;
  if (!j.is_object()) {
    *error = path + ": expected an object of marker names to labels, {\"tag0\": \"head\", ...}";
    return false;
  }
  for (const auto& [marker, label] : j.items()) {
    if (marker == "segments") continue;
    if (!label.is_string() || label.get<std::string>().empty()) {
      *error = path + ": the label of " + marker + " must be a non-empty string";
      return false;
    }
    set->labels[marker] = label.get<std::string>();
  }
  return !j.contains("segments") || ReadSegments(path, j["segments"], set, error);
}

}  // namespace dltsync
