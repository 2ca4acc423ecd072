#include "dltsync/video/decode_ahead.h"

namespace dltsync {

DecodeAhead::DecodeAhead(VideoReader* reader) : reader_(reader), thread_([this] { Decode(); }) {}

DecodeAhead::~DecodeAhead() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void DecodeAhead::Decode() {
  DecodedFrame decoded;
  for (;;) {
    GrayImage buffer;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return stop_ || ready_.size() < kFramesAhead; });
      if (stop_) return;
      if (!free_.empty()) buffer = std::move(free_.front()), free_.pop_front();
    }
    const bool more = reader_->Next(&decoded);
    if (more) buffer.Assign(decoded.gray);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!more) {
        ended_ = true;
      } else {
        Ahead a{decoded, std::move(buffer)};
        a.frame.gray = a.image.view();
        ready_.push_back(std::move(a));
      }
    }
    changed_.notify_all();
    if (!more) return;
  }
}

bool DecodeAhead::Next(DecodedFrame* frame) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!given_.image.pixels.empty()) free_.push_back(std::move(given_.image));
  given_ = Ahead{};
  changed_.wait(lock, [&] { return !ready_.empty() || ended_; });
  if (ready_.empty()) return false;
  given_ = std::move(ready_.front());
  ready_.pop_front();
  lock.unlock();
  changed_.notify_all();
  given_.frame.gray = given_.image.view();  // the image moved with it; its pixels did not
  *frame = given_.frame;
  return true;
}

}  // namespace dltsync
