// 3D output, points3d.csv (interface.md): header time_s,marker,x,y,z,rms_distance
// (and a seventh column, filled 0/1, when gaps were filled; rms_distance is
// then empty for the filled points).
// And the same data as OpenSim's TRC (tab-separated, one row per reference
// frame, X Y Z per marker; absent markers left blank), at frame_rate_hz.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "dltsync/core/trajectory.h"
#include "dltsync/io/text_sink.h"

namespace dltsync {

// The text goes to sink in pieces (text_sink.h; CollectInto for a string),
// so a long recording is never whole in memory; false when the sink fails.
// The samples go in (time, marker) order (core/trajectory.h): spooled
// (io/trajectory_spool.h) or in memory (TrajectoriesInMemory).
bool WritePointsCsv(const TrajectorySequence& samples, const TextSink& sink, std::string* error);

// labels: marker name -> label (markers without one keep their name).
bool WriteTrc(const TrajectorySequence& samples, double frame_rate_hz, const std::string& units,
              const std::string& file_name, const std::map<std::string, std::string>& labels, const TextSink& sink,
              std::string* error);

// The marker set file (docs/formats.md): {"tag0": "head", ...}, with an
// optional "segments": [["head", "neck"], ...] of label (or marker) pairs,
// the stick figure report.html draws.
struct MarkerSet {
  std::map<std::string, std::string> labels;                  // marker -> label
  std::vector<std::pair<std::string, std::string>> segments;  // marker names
};
bool ReadMarkerSet(const std::string& path, MarkerSet* set, std::string* error);

}  // namespace dltsync
