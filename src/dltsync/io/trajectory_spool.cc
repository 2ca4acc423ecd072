#include "dltsync/io/trajectory_spool.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace dltsync {
namespace {

// One sample as spooled: native layout, read back by the process that wrote it.
struct Record {
  double time_s, x, y, z, rms_distance;
  std::int32_t marker;
  std::int16_t cameras;
  std::int16_t filled;
};
static_assert(sizeof(Record) == 48);

// Records are read back in pieces of this many.
constexpr size_t kRecordsPerPiece = 1 << 16;

}  // namespace

bool TrajectorySpool::Open(std::string* error) { return file_.Open(error); }

bool TrajectorySpool::Append(const std::vector<TrajectorySample>& samples, std::string* error) {
  std::string bytes(samples.size() * sizeof(Record), '\0');
  for (size_t i = 0; i < samples.size(); ++i) {
    const TrajectorySample& s = samples[i];
    if (size_ + i > 0 && s.time_s < last_time_s_) {
      *error = "3D samples spooled out of time order";
      return false;
    }
    auto [it, added] = ids_.emplace(s.marker, static_cast<int>(names_.size()));
    if (added) {
      names_.push_back(s.marker);
      markers_.insert(std::lower_bound(markers_.begin(), markers_.end(), s.marker), s.marker);
    }
    frames_ += (size_ + i == 0 || s.time_s != last_time_s_);
    last_time_s_ = s.time_s;
    any_filled_ |= s.filled;
    const Record r{s.time_s,
                   s.point_in_world.x(),
                   s.point_in_world.y(),
                   s.point_in_world.z(),
                   s.rms_distance,
                   it->second,
                   static_cast<std::int16_t>(s.cameras),
                   static_cast<std::int16_t>(s.filled)};
    std::memcpy(&bytes[i * sizeof(Record)], &r, sizeof r);
  }
  size_ += samples.size();
  return file_.Write(bytes, error);
}

bool TrajectorySpool::ForEach(const std::function<bool(const TrajectorySample&)>& visit, std::string* error) const {
  std::string bytes;
  TrajectorySample s;
  for (size_t first = 0; first < size_; first += kRecordsPerPiece) {
    const size_t n = std::min(kRecordsPerPiece, size_ - first);
    if (!file_.ReadAt(first * sizeof(Record), n * sizeof(Record), &bytes, error)) return false;
    for (size_t i = 0; i < n; ++i) {
      Record r;
      std::memcpy(&r, &bytes[i * sizeof(Record)], sizeof r);
      s.time_s = r.time_s;
      s.marker = names_[r.marker];
      s.point_in_world = {r.x, r.y, r.z};
      s.rms_distance = r.rms_distance;
      s.cameras = r.cameras;
      s.filled = r.filled != 0;
      if (!visit(s)) return false;
    }
  }
  return true;
}

}  // namespace dltsync
