// A VideoReader on a thread of its own, decoding up to kFramesAhead frames
// ahead of the caller, so that decoding overlaps the work done on each frame
// (the tag tracker's) instead of waiting for it.
//
// FFmpeg's frame threads decode only the packets they are given, and the
// caller gives the next one only when it asks for the next frame: while the
// tracker worked on a frame, decoding stood still. On the gym-like 720p
// scene `dltsync detect` used 1.2 of the 2 cores. Each frame ahead holds a
// reference to the decoder's buffer (DecodedFrame::gray), not a copy, so
// that the decoder can go on into others.
#pragma once

#include <condition_variable>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

#include "dltsync/video/video_reader.h"

namespace dltsync {

class DecodeAhead {
 public:
  static constexpr size_t kFramesAhead = 4;
  // reader: opened; read from here on only through this (its stats and
  // error once Next has returned false).
  explicit DecodeAhead(VideoReader* reader);
  ~DecodeAhead();  // stops the decoding, if it had not ended
  DecodeAhead(const DecodeAhead&) = delete;
  DecodeAhead& operator=(const DecodeAhead&) = delete;

  // As VideoReader::Next.
  bool Next(DecodedFrame* frame);

 private:
  void Decode();

  VideoReader* reader_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<DecodedFrame> ready_;  // decoded, not yet given
  bool ended_ = false, stop_ = false;
  std::thread thread_;
};

}  // namespace dltsync
