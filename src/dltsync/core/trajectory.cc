#include "dltsync/core/trajectory.h"

#include <set>

namespace dltsync {

TrajectoriesInMemory::TrajectoriesInMemory(const std::vector<TrajectorySample>& samples)
    : order_(InTimeOrder(samples)) {
  std::set<std::string> names;
  for (size_t i = 0; i < order_.size(); ++i) {
    names.insert(order_[i]->marker);
    frames_ += i == 0 || order_[i]->time_s != order_[i - 1]->time_s;
    any_filled_ |= order_[i]->filled;
  }
  markers_.assign(names.begin(), names.end());
}

bool TrajectoriesInMemory::ForEach(const std::function<bool(const TrajectorySample&)>& visit, std::string*) const {
  for (const TrajectorySample* s : order_)
    if (!visit(*s)) return false;
  return true;
}

bool TrajectoriesWithout::Count(std::string* error) {
  for (const std::string& m : all_.markers())
    if (!left_out_.count(m)) markers_.push_back(m);
  frames_ = size_ = 0;
  any_filled_ = false;
  double last_time_s = 0.0;
  return ForEach(
      [&](const TrajectorySample& s) {
        frames_ += size_ == 0 || s.time_s != last_time_s;
        last_time_s = s.time_s;
        ++size_;
        any_filled_ |= s.filled;
        return true;
      },
      error);
}

bool TrajectoriesWithout::ForEach(const std::function<bool(const TrajectorySample&)>& visit, std::string* error) const {
  return all_.ForEach([&](const TrajectorySample& s) { return left_out_.count(s.marker) || visit(s); }, error);
}

bool ForEachFrame(const TrajectorySequence& samples, const FrameVisitor& visit, std::string* error) {
  const std::vector<std::string>& markers = samples.markers();
  std::vector<TrajectorySample> frame;  // the current time's samples
  std::vector<const TrajectorySample*> row(markers.size());
  const auto flush = [&]() {
    if (frame.empty()) return true;
    std::fill(row.begin(), row.end(), nullptr);
    for (const TrajectorySample& s : frame) {
      const auto at = std::lower_bound(markers.begin(), markers.end(), s.marker);
      if (at != markers.end() && *at == s.marker && row[at - markers.begin()] == nullptr)
        row[at - markers.begin()] = &s;
    }
    const bool ok = visit(frame.front().time_s, row);
    frame.clear();
    return ok;
  };
  bool visit_failed = false;
  const bool read = samples.ForEach(
      [&](const TrajectorySample& s) {
        if (!frame.empty() && s.time_s != frame.front().time_s && !flush()) return !(visit_failed = true);
        frame.push_back(s);
        return true;
      },
      error);
  if (!read) return false;
  return !visit_failed && flush();
}

}  // namespace dltsync
