// The pipeline's first stage: decode a video (or a photo) and digitise its
// markers, each frame's (or field's) rows with its true time, fields back in
// full-frame rows (interface.md, "Conventions").
//
// Markers: AprilTags (marker "tag<ID>", the default), ArUco markers and
// ChArUco corners (`aruco`), or round blobs followed by the blob tracker
// (`blobs`). The rows are streamed to a sink frame by frame and not kept,
// so memory stays flat however long the video.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "dltsync/core/digitised.h"
#include "dltsync/detect/blob_tracker.h"
#include "dltsync/detect/charuco_detector.h"
#include "dltsync/detect/tag_tracker.h"
#include "dltsync/video/video_reader.h"

namespace dltsync {

struct DigitiseOptions {
  VideoReaderOptions video;
  // AprilTags, unless aruco or blobs is set.
  TagTrackerOptions tags;
  // ArUco markers (and ChArUco corners, for a board) instead of AprilTags.
  std::optional<CharucoBoardSpec> aruco;
  // Blob markers instead of AprilTags (not with aruco).
  std::optional<BlobTrackerOptions> blobs;
  // When not empty, an H.264 video of the frames with every detection
  // circled and named and each marker's last second of track drawn, so a
  // user can see what was digitised (written whole, or not at all).
  std::string overlay_path;
  // Frames decoded ahead of the digitising (video/decode_ahead.h); 0: what
  // the tag tracker's searches need (TagTrackerOptions::FramesToDecodeAhead),
  // for a video digitised alone (detect). run digitises its videos side by
  // side, one a core, and asks for kFramesAheadSideBySide: there the other
  // video's work fills the cores, and 16 ahead only added memory and time
  // (bench/run_speed.sh: the 720p pair 165 -> 199 MB, the 1080p pair
  // 257 -> 316 MB and 2.80 -> 3.00 s, the gym-like 1080p pair 2.78 -> 2.99 s).
  size_t frames_ahead = 0;

  bool IsValid(std::string* error) const;
  // AprilTags, their centres from their patterns' fits (--tag-centres model,
  // or auto: the moving ones').
  bool FitsTagPatterns() const {
    return !aruco && !blobs &&
           (tags.detector.centres == TagCentres::kModel || tags.detector.centres == TagCentres::kModelWhereMoving);
  }
};

constexpr size_t kFramesAheadSideBySide = 4;

struct DigitiseSummary {
  DecodeStats stats;
  int full_frame_passes = 0, roi_passes = 0;  // the tag tracker's
  double searched_share = 0.0;                // of the searches' frames, the share they covered
  long long overlapping_left_out = 0;         // tags whose plate was not wholly in view (tag_tracker.h)
  long long found_looking_back = 0;           // tags found by looking back from a whole-frame search
  long long remeasured = 0;                   // tracked tags re-measured at their prediction (no region pass)
  long long model_fitted = 0;                 // detections fitted by their pattern (--tag-centres model, auto)
  long long model_carried = 0;                // still tags' detections carrying a fit's shift (auto)
  std::vector<std::string> warnings;          // what users trip over (VFR, gaps, ...)
  long long detections = 0;                   // rows found
  bool fields = false;                        // the video was split into fields (rows are per field)
};

// Receives each frame's rows as soon as they are found.
using DetectionSink = std::function<bool(const std::vector<DetectedRow>& frame_rows, std::string* error)>;

// Decodes `media` and digitises it into sink; progress(frames_done) is
// called now and then (may be empty). False with *error for undecodable,
// truncated or marker-less media, or when the sink fails.
bool Digitise(const std::string& media, const DigitiseOptions& options, const DetectionSink& sink,
              const std::function<void(int)>& progress, DigitiseSummary* summary, std::string* error);

// Blob digitising as a user asks for it: bright or dark blobs standing
// min_contrast grey levels from their background, named from the first-frame
// positions at names_path (io/marker_positions.h) or, when it
// is empty, blob1, blob2, ...
bool MakeBlobTrackerOptions(bool bright, double min_contrast, const std::string& names_path,
                            BlobTrackerOptions* options, std::string* error);

// Field row j of a frame split into fields of parity p (0 top, 1 bottom) is
// frame row 2 j + p; parity < 0: a whole frame, rows unchanged.
inline double FrameRow(double field_row_px, int field_parity) {
  return field_parity < 0 ? field_row_px : 2.0 * field_row_px + field_parity;
}
inline double FieldRow(double frame_row_px, int field_parity) {
  return field_parity < 0 ? frame_row_px : (frame_row_px - field_parity) / 2.0;
}

}  // namespace dltsync
