// The overlay video of `detect --overlay`: every frame with its detections
// circled and named, and each marker's last 50 positions drawn as a trail,
// H.264 (CRF 23), so a user can see what was digitised.
#pragma once

#include <deque>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "dltsync/core/digitised.h"
#include "dltsync/video/video_reader.h"
#include "dltsync/video/video_writer.h"

namespace dltsync {

class OverlayWriter {
 public:
  explicit OverlayWriter(std::string path) : path_(std::move(path)) {}
  // Draws frame (a field is drawn at its own height) with its rows (in
  // full-frame rows); the file is opened at the first frame.
  bool Write(const DecodedFrame& frame, const std::vector<DetectedRow>& rows, std::string* error);
  bool Close(std::string* error);

 private:
  std::string path_;
  std::unique_ptr<VideoWriter> writer_;
  std::map<std::string, std::deque<cv::Point2f>> trails_;
};

}  // namespace dltsync
