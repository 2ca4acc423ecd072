// A VideoReader on a thread of its own, decoding up to frames_ahead frames
// ahead of the caller, so that decoding overlaps the work done on each frame
// (the tag tracker's) instead of waiting for it.
//
// FFmpeg's frame threads decode only the packets they are given, and the
// caller gives the next one only when it asks for the next frame: while the
// tracker worked on a frame, decoding stood still. On the gym-like 720p
// scene `dltsync detect` used 1.2 of the 2 cores. Each frame ahead holds a
// reference to the decoder's luma buffer (DecodedFrame::gray), not a copy,
// so that the decoder can go on into others.
//
// How far ahead: the tracker's work is uneven, a search for new tags every
// full_frame_interval frames and little between them, so the decoder must
// be able to run on through a whole interval. On the gym-like 720p clip of
// 500 frames (perf stat -r 5, searches every 10 frames) `detect` took
// 0.83 s with 4 or 8 frames ahead and 0.75-0.76 s with 12, 16 or 20
// (decoding alone 0.49 s), the CSV the same; at 1080p 1.53 s against 1.38-
// 1.40 s with 16 (decoding 1.02 s). Peak memory 120 -> 136 MB at 720p.
// run, digitising its videos side by side, keeps 4 (pipeline/digitise.h).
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
  // reader: opened; read from here on only through this (its stats and
  // error once Next has returned false). frames_ahead: at least 1.
  DecodeAhead(VideoReader* reader, size_t frames_ahead);
  ~DecodeAhead();  // stops the decoding, if it had not ended
  DecodeAhead(const DecodeAhead&) = delete;
  DecodeAhead& operator=(const DecodeAhead&) = delete;

  // As VideoReader::Next.
  bool Next(DecodedFrame* frame);

 private:
  void Decode();

  VideoReader* reader_;
  const size_t frames_ahead_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<DecodedFrame> ready_;  // decoded, not yet given
  bool ended_ = false, stop_ = false;
  std::thread thread_;
};

}  // namespace dltsync
