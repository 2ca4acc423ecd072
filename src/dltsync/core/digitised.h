// Digitised marker data: what `detect` writes and `calibrate`, `sync` and
// `reconstruct` read (interface.md, "Digitised data").
//
// A DigitisedRow is one line of the CSV. A Track is one marker's samples in
// one camera, one per frame, in increasing time; a CameraData is every track
// of one camera. Times are on that camera's own clock, in seconds.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace dltsync {

struct DigitisedRow {
  int frame = 0;        // 0-based decoded frame (or field) index
  double time_s = 0.0;  // on the camera's own clock
  std::string marker;
  double u_px = 0.0;
  double v_px = 0.0;
  // How much the observation counts, in (0, 1]: the CSV's weight column (a
  // keypoint's likelihood), 1 where there is none. An observation of weight
  // w counts as one whose pixel noise has variance sigma^2 / w.
  double weight = 1.0;
};

// One detection as digitising finds it: its row and how sure the detector
// was (the extra columns of detect's CSV).
struct DetectedRow {
  DigitisedRow row;
  double decision_margin = 0.0;  // AprilTag's decision margin; a blob's peak contrast, grey levels; else 0
  int hamming = 0;               // bits the AprilTag decoder corrected
};

struct TrackSample {
  int frame = 0;
  float weight = 1.0f;  // DigitisedRow::weight (in the padding after frame)
  double time_s = 0.0;
  double u_px = 0.0;
  double v_px = 0.0;
};

struct Track {
  std::string marker;
  std::vector<TrackSample> samples;  // strictly increasing frame and time_s
};

struct CameraData {
  std::string name;             // "cam1", ...
  std::vector<Track> tracks;    // sorted by marker name
  double first_time_s = 0.0;    // first and last time of any row: the
  double last_time_s = 0.0;     // extent of the recording
  double frame_period_s = 0.0;  // median time step between distinct frames

  const Track* Find(const std::string& marker) const;
};

// What BuildCameraData had to leave out, for the user to be told.
struct DigitisedIssues {
  // (marker, frame) pairs where one marker had several rows in one frame;
  // the marker is left out of that frame (interface.md).
  std::vector<std::pair<std::string, int>> duplicates;
  // Frames whose time did not increase with the frame index.
  std::vector<int> non_monotonic_frames;
};

// Markers seen more than once in one frame (an id printed twice, a sheet of
// identical tags): interface.md has detect write every row and every
// consumer leave such a marker out of that frame and say so. Collected frame
// by frame; told as one line per marker, not one per frame.
class RepeatedMarkers {
 public:
  // marker had `rows` rows (> 1) in frame.
  void Add(const std::string& marker, int frame, int rows);
  // One frame's rows: each marker with more than one is added.
  void AddFrame(int frame, const std::vector<std::string>& markers_of_rows);
  bool empty() const { return markers_.empty(); }
  size_t size() const { return markers_.size(); }
  // "tag0: 12 rows in frame 0" or "tag0: several rows in 14 frames (first
  // 3, at most 2 in one)", one per marker, with what a consumer does with it.
  std::vector<std::string> Lines() const;

 private:
  struct Seen {
    int frames = 0, first_frame = 0, most = 0;
  };
  std::map<std::string, Seen> markers_;
};

// Builds a CameraData from rows given one at a time, in any order, holding
// only what the CameraData will: one TrackSample (32 bytes) per row and one
// time per frame. So a long video can be digitised straight into its tracks,
// with no list of rows (a DigitisedRow, with its marker name, is twice the
// size) and no index over them.
class CameraDataBuilder {
 public:
  void Add(int frame, double time_s, const std::string& marker, double u_px, double v_px, double weight = 1.0);
  void Add(const DigitisedRow& row) { Add(row.frame, row.time_s, row.marker, row.u_px, row.v_px, row.weight); }
  // As BuildCameraData below; the builder is left empty.
  bool Finish(const std::string& name, CameraData* camera, DigitisedIssues* issues, std::string* error);

 private:
  std::map<std::string, std::vector<TrackSample>> tracks_;  // a few dozen markers
  // (frame, time) as the rows came, a frame once per run of its rows.
  std::vector<std::pair<int, double>> frame_times_;
};

// The recording's extent from its frames' (index, time) pairs, in any order,
// a frame possibly more than once: camera->first_time_s, last_time_s and
// frame_period_s (the median step between consecutive frame indices). False
// (with *error) when there are none, when one frame has two times, or when
// times do not increase with the frame index (listed in *issues).
bool FrameExtent(const std::string& name, std::vector<std::pair<int, double>> frames, CameraData* camera,
                 DigitisedIssues* issues, std::string* error);

// Groups rows into per-marker tracks. Rows may come in any order. Returns
// false (with *error set) only when the rows are empty or the times are not
// increasing with frame index; duplicates are dropped and listed in *issues.
bool BuildCameraData(const std::string& name, const std::vector<DigitisedRow>& rows, CameraData* camera,
                     DigitisedIssues* issues, std::string* error);

}  // namespace dltsync
