// The pipeline's calibration stage: every camera's DLT from the control
// points of a calibration object (interface.md, "calibrate").
//
// Each control point is taken at its median image position over the frames
// [first_frame, last_frame] in which that camera saw it. A point seen in
// fewer than half as many of those frames as the camera's best-seen point is
// left out (with a warning, as long as kMinControlPointsKept remain): the
// object stands still, so a point missing from most frames is hidden there,
// and where it is found, partly hidden (its edge may be the occluder's: on
// the giant-circles sample, cam2's tag17, behind a wrist's plate, is found
// in 47 of 150 frames and 0.49 px off its true centre in every one). A
// hand-digitised object, each point in one frame, loses none. The DLT of
// `parameters` (11, 12 or 16 coefficients, dlt/calibrate.h; 0: per camera
// the model that RecommendDltModel picks from the held-out errors) is fitted
// to them. Every model is assessed on the way (reprojection and held-out
// RMS, px) for the report. The object's tracks are read from the source a
// few at a time, so a long recording is never whole in memory.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "dltsync/core/camera_source.h"
#include "dltsync/dlt/calibrate.h"
#include "dltsync/io/object_json.h"

namespace dltsync {

struct CameraCalibrationOptions {
  // Frames to take the control points from, both included (default: all).
  int first_frame = 0;
  int last_frame = std::numeric_limits<int>::max();
  // DLT coefficients: 11, 12 or 16; 0 (the default) picks per camera by
  // held-out error (RecommendDltModel).
  int parameters = 0;

  bool IsValid(std::string* error) const;
};

// A camera whose DLT leaves more reprojection error than kMaxCalibrationRmsPx
// is not calibrated (its points do not fit one camera); above
// kWarnCalibrationRmsPx it is, with a warning. Tag detections are good to a
// few tenths of a pixel and hand digitising to about one.
constexpr double kMaxCalibrationRmsPx = 20.0;
constexpr double kWarnCalibrationRmsPx = 1.5;
// Intermittent control points are left out only while this many remain.
constexpr size_t kMinControlPointsKept = 12;

struct CalibrationResult {
  std::vector<Dlt> dlts;                                // per camera
  std::vector<DltCalibration> per_camera;               // the model used
  std::vector<std::vector<DltModelAssessment>> models;  // per camera: 11, 12, 16
  std::vector<int> recommended;                         // per camera, parameters (0: none)
  std::vector<std::vector<ControlPointObservation>> observations;
  DltErrorReport dlt_error;           // control points reconstructed from every camera
  std::vector<std::string> warnings;  // each names its camera
};

// False with a message naming the camera when it sees none of the object's
// points, too few, or a degenerate set of them, when its DLT cannot be right
// (kMaxCalibrationRmsPx), or naming the pair when two cameras cannot
// triangulate (dlt/camera_geometry.h).
bool CalibrateCameras(const CalibrationObject& object, const CameraSource& cameras,
                      const CameraCalibrationOptions& options, CalibrationResult* result, std::string* error);

// The object's points among camera's markers; 0 means the object file and
// the digitising disagree on names.
int ObjectPointsSeen(const CalibrationObject& object, const CameraData& camera);

}  // namespace dltsync
