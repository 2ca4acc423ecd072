// run's digitised data, kept on disk while the run goes on: each camera's
// CSV (interface.md, "Digitised data") is spooled to an unnamed temporary
// file as its frames are digitised, and read back by time
// (core/camera_source.h) by the stages that need tracks. Memory holds, per
// camera, the set of marker names and 24 bytes a frame (its index, its time,
// and where its rows start in the spool), so a long recording is never whole
// in memory; what it writes out at the end is the camera's *_uv.csv.
//
// Rows go in frame by frame, in increasing frame order (as detect finds
// them), each with its CSV line: frame,time_s,marker,u,v[,...].
#pragma once

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "dltsync/core/camera_source.h"
#include "dltsync/io/atomic_file.h"

namespace dltsync {

class DigitisedSpool : public CameraSource {
 public:
  // Opens one spool per camera, each starting with `header` (the CSV header
  // line, with its newline).
  bool Open(const std::vector<std::string>& names, const std::string& header, std::string* error);
  // rows and lines (one CSV line per row, same order) of whole frames, in
  // frame order. Safe to call for different cameras from different threads.
  bool Append(size_t camera, const std::vector<DigitisedRow>& rows, size_t first_row, const std::string& lines,
              std::string* error);
  // Once every row is in: the recording's extent (FrameExtent's checks).
  bool Finish(size_t camera, std::string* error);
  // The camera's CSV as spooled, header first, appended to out.
  bool CopyTo(size_t camera, AtomicFileWriter* out, std::string* error) const;
  // The times of the frames that have rows, ascending.
  std::vector<double> FrameTimes(size_t camera) const;

  size_t size() const override { return cameras_.size(); }
  const CameraData& Extent(size_t camera) const override { return cameras_[camera].extent; }
  bool Load(size_t camera, const std::vector<TimeInterval>& intervals, const std::set<std::string>* markers,
            std::shared_ptr<const CameraData>* out, std::string* error) const override;
  bool SampleTimesIn(size_t camera, double begin_s, double end_s, double* first_s, double* last_s) const override;

 private:
  struct Camera {
    std::unique_ptr<SpoolFile> csv;
    std::vector<int> frames;            // frames with rows, ascending
    std::vector<double> times_s;        // per frame
    std::vector<size_t> offsets;        // per frame: where its first row starts in csv
    std::set<std::string> markers;
    CameraData extent;
  };
  std::vector<Camera> cameras_;
};

}  // namespace dltsync
