// Encoding gray frames to a video file through libavformat/libavcodec:
// H.264 (libx264, yuv420p, constant rate factor) in MP4, or FFV1 (lossless,
// gray) in MKV. Frame k gets pts k in the time base fps_den / fps_num, so the
// file's timestamps are exactly k * fps_den / fps_num seconds. Interlaced
// content is flagged with its field order (the fields are woven by the caller).
#pragma once

#include <memory>
#include <string>

#include "dltsync/core/image.h"

namespace dltsync {

struct VideoWriterOptions {
  enum class Codec { kH264, kFfv1 };
  Codec codec = Codec::kH264;
  int width = 0, height = 0;      // even, for yuv420p
  int fps_num = 50, fps_den = 1;  // frame rate fps_num / fps_den (59.94: 60000 / 1001)
  int crf = 18;                   // H.264 quality: 0 lossless .. 51 worst; 18 is visually lossless
  enum class Scan { kProgressive, kTopFieldFirst, kBottomFieldFirst };
  Scan scan = Scan::kProgressive;
  int threads = 2;

  bool IsValid(std::string* error) const;
};

class VideoWriter {
 public:
  VideoWriter();
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  bool Open(const std::string& path, const VideoWriterOptions& options, std::string* error);
  // Appends the next frame (the image must be width x height), stamped with
  // pts (in frames of the nominal rate; increasing), or with the previous pts
  // + 1 when pts < 0. Explicit pts make dropped frames and variable rates.
  bool Write(const GrayView& image, std::string* error, long long pts = -1);
  // Flushes the encoder and writes the trailer. Called by the destructor too.
  bool Close(std::string* error);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dltsync
