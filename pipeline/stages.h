// The stages of the pipeline as functions over plain data, shared by the
// commands: digitising a video, calibrating every camera from an object.
#pragma once

#include <string>
#include <vector>

#include "dltsync/core/camera_source.h"
#include "dltsync/core/digitised.h"
#include "dltsync/detect/blob_tracker.h"
#include "dltsync/detect/charuco_detector.h"
#include "dltsync/detect/tag_tracker.h"
#include "dltsync/dlt/calibrate.h"
#include "dltsync/io/object_json.h"
#include "dltsync/video/video_reader.h"

namespace dltsync {

// Decodes media and digitises its AprilTags (marker "tag<ID>"), fields back
// in full-frame rows. progress(frames_done) is called now and then. Returns
// false with *error for undecodable, truncated or marker-less media.
struct DetectResult {
  std::vector<DigitisedRow> rows;
  std::vector<double> decision_margin;  // per row
  std::vector<int> hamming;             // per row
  DecodeStats stats;
  int full_frame_passes = 0, roi_passes = 0;
  std::vector<std::string> warnings;  // what users trip over (VFR, gaps, ...)
  long long detections = 0;           // rows found, kept in rows or streamed
};
// Receives each frame's detections as soon as they are found: result.rows
// from first_row on (FormatDetectionLines(result, first_row) are their CSV
// lines). They are let go when it returns.
using DetectionStream = std::function<bool(const DetectResult& result, size_t first_row, std::string* error)>;
// aruco: when given, ArUco markers and ChArUco corners instead of AprilTags.
// overlay_path: when not empty, an H.264 video of the frames with every
// detection circled and named and each marker's last second of track drawn,
// so a user can see what was digitised (written whole, or not at all).
// stream: when given, the rows go to it frame by frame and are not kept in
// result->rows, so memory stays flat however long the video.
// blobs: when given (and no aruco), blob markers instead of AprilTags,
// followed by the blob tracker and named as it names them.
bool DetectVideo(const std::string& media, const VideoReaderOptions& video, const TagTrackerOptions& tags,
                 const std::function<void(int)>& progress, DetectResult* result, std::string* error,
                 const CharucoBoardSpec* aruco = nullptr, const std::string& overlay_path = "",
                 const DetectionStream& stream = nullptr, const BlobTrackerOptions* blobs = nullptr);
// Blob digitising as a user asks for it: bright or dark blobs standing
// min_contrast grey levels from their background, named from the marker set
// at names_path (first-frame positions, io/marker_positions.h) or, when it
// is empty, blob1, blob2, ...
bool MakeBlobTrackerOptions(bool bright, double min_contrast, const std::string& names_path,
                            BlobTrackerOptions* options, std::string* error);
// The digitised CSV of detect: a header, then FormatDetectionLines.
std::string FormatDetections(const DetectResult& result);
std::string DetectionsCsvHeader();
// result's rows from `first` on, one CSV line each.
std::string FormatDetectionLines(const DetectResult& result, size_t first = 0);

// Calibrates each camera from the object's points: each point at its median
// position over frames [first, last], with the DLT of `parameters` (11, 12,
// 16; 0: the model RecommendDltModel picks for that camera). Every model is
// assessed on the way (reprojection and held-out errors), for the report.
// Fails (with a message naming the camera) when a camera sees too few or
// degenerate points.
struct CalibrationResult {
  std::vector<Dlt> dlts;
  std::vector<DltCalibration> per_camera;
  std::vector<std::vector<DltModelAssessment>> models;  // per camera: 11, 12, 16
  std::vector<int> recommended;                         // per camera, parameters
  std::vector<std::vector<ControlPointObservation>> observations;
  DltErrorReport dlt_error;
};
bool CalibrateCameras(const CalibrationObject& object, const std::vector<CameraData>& cameras, int first, int last,
                      int parameters, CalibrationResult* result, std::string* error);
// The same, the object's tracks read from `cameras` a few at a time.
bool CalibrateCameras(const CalibrationObject& object, const CameraSource& cameras, int first, int last,
                      int parameters, CalibrationResult* result, std::string* error);
// Per camera: the points, each model's reprojection and held-out RMS, the
// one recommended and the one used; then the DLT error.
void PrintCalibration(const CalibrationResult& result, const std::vector<CameraData>& cameras,
                      const std::string& units);

}  // namespace dltsync
