// Decoding any file FFmpeg reads into 8-bit gray frames with true times.
//
// time_s = (pts - pts of the first frame) * time_base (interface.md), from
// each frame's best-effort timestamp, never index / nominal fps unless the
// caller overrides a broken container with fps_override. The gray view is
// the decoder's own luma plane when its format has one (no copy: the frame
// shares the decoder's reference to it), otherwise a swscale conversion.
// Interlaced streams can be split into fields: each field is a sample at
// its own instant (the second field half a frame later), its view every
// other row of the frame (stride doubled, no copy); row j of a field is
// full-frame row 2 j + parity. Frames are produced as they are decoded:
// memory does not grow with the length of the video.
#pragma once

#include <memory>
#include <string>

#include "dltsync/core/image.h"

namespace dltsync {

struct VideoReaderOptions {
  enum class Fields { kAuto, kOff, kTopFirst, kBottomFirst };
  // kAuto splits streams flagged interlaced, in their own field order.
  Fields fields = Fields::kAuto;
  // > 0: time_s = index / fps_override instead of the timestamps.
  double fps_override = 0.0;
  // FFmpeg's decoding threads (its frame threads for H.264). One: the
  // reader already decodes on a thread of its own (decode_ahead.h) beside
  // the tracker, and run's videos share the cores. Measured on the gym-like
  // scene of bench/run_speed.sh, 2 against 1, the same detections: detect
  // 1.08 against 0.98 s at 720p (1.95 against 1.85 s at 1080p), run of the
  // 720p pair 2.16 against 1.94 s and 155 against 142 MB, its 3 cameras
  // 3.15 against 2.96 s. More helps only where decoding costs more than
  // digitising each frame.
  int decoder_threads = 1;
};

struct DecodedFrame {
  int index = 0;  // 0-based decoded frame (or field) index
  double time_s = 0.0;
  // Valid, and unchanged, while gray.owner (a reference to the decoder's
  // luma plane, or to its conversion to gray) lives: held without a copy.
  SharedGray gray;
  int field_parity = -1;  // -1 progressive; else the field's first full-frame row (0 or 1)
};

// What the decoding saw, for the user: problems that break naive timing.
struct DecodeStats {
  int frames = 0;                  // decoded frames (not fields)
  long long container_frames = 0;  // what the container claims, 0 if unknown
  double nominal_fps = 0.0;        // the stream's average frame rate
  int repeated_timestamps = 0;     // frames whose pts equals the previous one
  int timestamp_gaps = 0;          // steps over 1.5 nominal periods (dropped frames)
  double min_step_s = 0.0, max_step_s = 0.0;
  bool variable_frame_rate = false;  // steps differ by more than 10% of the median
  double rotation_deg = 0.0;         // display-matrix rotation metadata
  bool interlaced = false;
  double container_duration_s = 0.0;  // the video stream's (or the file's) declared duration, 0 if unknown
  // Decoding stopped at a damaged packet, or the frames end well before the
  // declared duration (under 90% of its frames, 2 frames' slack).
  bool truncated = false;
  std::string codec_name;
};

class VideoReader {
 public:
  VideoReader();
  ~VideoReader();
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  bool Open(const std::string& path, const VideoReaderOptions& options, std::string* error);
  // Returns false at the end of the stream (or on an error: error() is set).
  bool Next(DecodedFrame* frame);
  const std::string& error() const;
  const DecodeStats& stats() const;
  int width() const;
  int height() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dltsync
