// Digitised data kept on disk while a command works on it: each camera's
// rows are spooled, in a binary form, to an unnamed temporary file as they
// are digitised or read from a CSV, and read back by time
// (core/camera_source.h) by the stages that need tracks. Memory holds, per
// camera, its marker names and 24 bytes a frame (its index, its time and
// where its rows start in the spool), so a long recording is never whole in
// memory. `run` writes a camera's *_uv.csv from its spool once, at the end;
// `sync`, `calibrate` and `reconstruct` spool the CSVs they are given
// (SpoolUvCsv), so that every command reads digitised data the same way.
//
// Rows go in frame by frame, in increasing frame order (as detect finds
// them). Every row is kept (the CSV written back holds them all); a marker
// with several rows in one frame is left out of that frame when the camera
// is loaded (interface.md), and listed in repeated().
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "dltsync/core/camera_source.h"
#include "dltsync/io/atomic_file.h"
#include "dltsync/io/text_sink.h"
#include "dltsync/io/uv_csv.h"

namespace dltsync {

class DigitisedSpool : public CameraSource {
 public:
  // Opens one spool per camera.
  bool Open(const std::vector<std::string>& names, std::string* error);
  // Rows of whole frames, in frame order. Safe to call for different cameras
  // from different threads. camera < size() (DLTSYNC_CHECK), here and in Load.
  bool Append(size_t camera, const std::vector<DetectedRow>& rows, std::string* error);
  // Forgets every row of camera, to spool it again.
  bool Clear(size_t camera, std::string* error);
  // Once every row is in: the recording's extent (FrameExtent's checks).
  bool Finish(size_t camera, std::string* error);
  // The camera's rows as detect's CSV (DetectedRowsCsvHeader, then
  // FormatDetectedRows), appended to out a piece at a time.
  bool CopyTo(size_t camera, const TextSink& sink, std::string* error) const;
  // The times of the frames that have rows, ascending.
  std::vector<double> FrameTimes(size_t camera) const;
  // The markers with several rows in a frame (core/digitised.h).
  const RepeatedMarkers& repeated(size_t camera) const { return cameras_[camera].repeated; }

  size_t size() const override { return cameras_.size(); }
  const CameraData& Extent(size_t camera) const override { return cameras_[camera].extent; }
  bool Load(size_t camera, const std::vector<TimeInterval>& intervals, const std::set<std::string>* markers,
            std::shared_ptr<const CameraData>* out, std::string* error) const override;
  bool SampleTimesIn(size_t camera, double begin_s, double end_s, double* first_s, double* last_s) const override;

 private:
  struct Record;
  // Records [first, last) of camera, a piece at a time, to visit.
  bool ReadRecords(size_t camera, size_t first, size_t last, const std::function<bool(const Record&)>& visit,
                   std::string* error) const;
  struct Camera {
    std::unique_ptr<SpoolFile> records;
    size_t count = 0;                       // records spooled
    std::vector<int> frames;                // frames with rows, ascending
    std::vector<double> times_s;            // per frame
    std::vector<size_t> first;              // per frame: its first record
    std::vector<std::string> marker_names;  // a record's marker, by index
    std::map<std::string, int> marker_index;
    RepeatedMarkers repeated;
    CameraData extent;
  };
  std::vector<Camera> cameras_;
};

// Spools the digitised CSV at path (io/uv_csv.h) as `camera` of spool,
// which must be open, and finishes it. Rows in frame order stream through;
// a file whose frames are out of order is read whole and sorted first (its
// memory then grows with its length).
bool SpoolUvCsv(const std::string& path, const UvCsvOptions& options, size_t camera, DigitisedSpool* spool,
                std::string* error);

}  // namespace dltsync
