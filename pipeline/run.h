// `run` and `check-genlock` as one library call: every video digitised into
// a spool (two at a time, one per core), every camera calibrated (from the
// object in the trial videos, from calibration videos, or a given DLT
// file), then synchronised. Every input is opened and parsed by PrepareRun
// before the first frame is decoded.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dltsync/io/digitised_spool.h"
#include "dltsync/io/object_json.h"
#include "dltsync/sync/offset_search.h"
#include "pipeline/calibrate.h"
#include "pipeline/digitise.h"

namespace dltsync {

struct RunOptions {
  std::vector<std::string> videos;  // one per camera, in order (at least 2)
  std::string object_path;          // calibration object JSON; may be empty with dlt_path
  std::string units;                // without an object: the DLTs' units ("" for m)
  // Calibration: a DLT file (its heights when in DLTdv's convention), or
  // one video of the object per camera, or else the trial videos
  // themselves (calibration.first_frame..last_frame).
  std::string dlt_path;
  std::vector<double> dltdv_heights;
  std::vector<std::string> calib_videos;
  CameraCalibrationOptions calibration;
  // One per video (blob names differ from camera to camera), or one for all.
  std::vector<DigitiseOptions> digitise;
  SyncOptions sync;

  bool IsValid(std::string* error) const;
  const DigitiseOptions& DigitiseOptionsFor(size_t video) const;
};

// What run and check-genlock share once they have synchronised.
struct RunState {
  CalibrationObject object;
  std::vector<Dlt> given_dlts;  // from dlt_path, read by PrepareRun
  DigitisedSpool cameras;       // every camera's rows, on disk
  std::vector<DigitiseSummary> digitised;
  CalibrationResult calibration;  // dlts always set; the rest only when calibrated here
  SyncResult sync;
  // The DLTs sync comes from and the 3D is reconstructed with: the
  // calibration's, refined jointly with the timing when that was kept
  // (sync.calibration says).
  std::vector<Dlt> dlts;
  // The splines the sync fitted to whole recordings, for the reconstruction.
  std::unique_ptr<TrackSplineCache> splines;
};

// Frames digitised so far, per video; called from the caller's thread.
using DigitiseProgress = std::function<void(const std::vector<int>& frames_done)>;

// Checks options, reads the object and the DLT file, probes every video.
bool PrepareRun(const RunOptions& options, RunState* state, std::string* error);

// Digitises videos[i] as camera i of *spool (cam1, cam2, ...), at most two
// at a time; each video's warnings are in its summary.
bool DigitiseVideos(const std::vector<std::string>& videos, const RunOptions& options, const DigitiseProgress& progress,
                    DigitisedSpool* spool, std::vector<DigitiseSummary>* summaries, std::string* error);

// After PrepareRun: digitise, calibrate, synchronise.
bool DigitiseCalibrateSynchronise(const RunOptions& options, const DigitiseProgress& progress, RunState* state,
                                  std::string* error);

}  // namespace dltsync
