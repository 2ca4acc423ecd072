// run's 3D samples, kept on disk between their reconstruction and the
// writing of points3d.csv, .trc, .c3d and the report: appended window by
// window, in time order, to an unnamed temporary file (48 bytes a sample),
// and read back in pieces as often as a writer needs (core/trajectory.h).
// Memory holds the marker names and the counts the files' headers need.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "dltsync/core/trajectory.h"
#include "dltsync/io/atomic_file.h"

namespace dltsync {

class TrajectorySpool final : public TrajectorySequence {
 public:
  bool Open(std::string* error);
  // Samples in (time, marker) order, none earlier than those appended before.
  bool Append(const std::vector<TrajectorySample>& samples, std::string* error);

  const std::vector<std::string>& markers() const override { return markers_; }
  size_t frames() const override { return frames_; }
  size_t size() const override { return size_; }
  bool any_filled() const override { return any_filled_; }
  bool ForEach(const std::function<bool(const TrajectorySample&)>& visit, std::string* error) const override;

 private:
  SpoolFile file_;
  std::map<std::string, int> ids_;    // marker -> its number in the file
  std::vector<std::string> names_;    // by number
  std::vector<std::string> markers_;  // sorted
  size_t frames_ = 0, size_ = 0;
  double last_time_s_ = 0.0;
  bool any_filled_ = false;
};

}  // namespace dltsync
