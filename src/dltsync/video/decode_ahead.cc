#include "dltsync/video/decode_ahead.h"

#include <algorithm>

namespace dltsync {

DecodeAhead::DecodeAhead(VideoReader* reader, size_t frames_ahead)
    : reader_(reader), frames_ahead_(std::max<size_t>(frames_ahead, 1)), thread_([this] { Decode(); }) {}

DecodeAhead::~DecodeAhead() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void DecodeAhead::Decode() {
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return stop_ || ready_.size() < frames_ahead_; });
      if (stop_) return;
    }
    DecodedFrame decoded;
    const bool more = reader_->Next(&decoded);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (more)
        ready_.push_back(std::move(decoded));
      else
        ended_ = true;
    }
    changed_.notify_all();
    if (!more) return;
  }
}

bool DecodeAhead::Next(DecodedFrame* frame) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return !ready_.empty() || ended_; });
  if (ready_.empty()) return false;
  *frame = std::move(ready_.front());
  ready_.pop_front();
  lock.unlock();
  changed_.notify_all();
  return true;
}

}  // namespace dltsync
