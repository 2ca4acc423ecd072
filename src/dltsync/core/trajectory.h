// Reconstructed 3D marker positions (interface.md, points3d.csv):
// time_s on the reference clock, position in object units, and r, the RMS
// distance of the point from its planes (eq. 4 of the method).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <functional>
#include <set>
#include <string>
#include <vector>

namespace dltsync {

struct TrajectorySample {
  double time_s = 0.0;
  std::string marker;
  Eigen::Vector3d point_in_world = Eigen::Vector3d::Zero();
  double rms_distance = 0.0;
  int cameras = 0;      // how many cameras saw it
  bool filled = false;  // interpolated across a gap, not reconstructed (rms_distance is then NaN)
};

// Pointers to the samples in (time, marker) order (the order in which
// ReconstructTrajectories gives them; sorted here if they are not): 8 bytes
// a sample, for writers that go through them frame by frame.
inline std::vector<const TrajectorySample*> InTimeOrder(const std::vector<TrajectorySample>& samples) {
  std::vector<const TrajectorySample*> order;
  order.reserve(samples.size());
  for (const TrajectorySample& s : samples) order.push_back(&s);
  const auto before = [](const TrajectorySample* a, const TrajectorySample* b) {
    return a->time_s != b->time_s ? a->time_s < b->time_s : a->marker < b->marker;
  };
  if (!std::is_sorted(order.begin(), order.end(), before)) std::stable_sort(order.begin(), order.end(), before);
  return order;
}

// 3D samples that a writer goes through, once or more, in (time, marker)
// order, with what file headers need before them: in memory
// (TrajectoriesInMemory) or spooled to disk (io/trajectory_spool.h).
class TrajectorySequence {
 public:
  virtual ~TrajectorySequence() = default;
  virtual const std::vector<std::string>& markers() const = 0;  // every marker with a sample, sorted
  virtual size_t frames() const = 0;                            // distinct times
  virtual size_t size() const = 0;                              // samples
  virtual bool any_filled() const = 0;
  // visit(sample) for each sample in order; false as soon as visit returns
  // false or the samples cannot be read (*error set by whichever failed).
  virtual bool ForEach(const std::function<bool(const TrajectorySample&)>& visit, std::string* error) const = 0;
};

// Another sequence's samples (it must outlive this) but those of the markers
// left out (run's TRC and C3D without the calibration object's points).
// Counting reads the sequence once: call Count before anything else.
class TrajectoriesWithout final : public TrajectorySequence {
 public:
  TrajectoriesWithout(const TrajectorySequence& all, std::set<std::string> left_out)
      : all_(all), left_out_(std::move(left_out)) {}
  bool Count(std::string* error);
  const std::vector<std::string>& markers() const override { return markers_; }
  size_t frames() const override { return frames_; }
  size_t size() const override { return size_; }
  bool any_filled() const override { return any_filled_; }
  bool ForEach(const std::function<bool(const TrajectorySample&)>& visit, std::string* error) const override;

 private:
  const TrajectorySequence& all_;
  std::set<std::string> left_out_;
  std::vector<std::string> markers_;
  size_t frames_ = 0, size_ = 0;
  bool any_filled_ = false;
};

// Samples in memory (which must outlive it), in time order (InTimeOrder).
class TrajectoriesInMemory final : public TrajectorySequence {
 public:
  explicit TrajectoriesInMemory(const std::vector<TrajectorySample>& samples);
  const std::vector<std::string>& markers() const override { return markers_; }
  size_t frames() const override { return frames_; }
  size_t size() const override { return order_.size(); }
  bool any_filled() const override { return any_filled_; }
  bool ForEach(const std::function<bool(const TrajectorySample&)>& visit, std::string* error) const override;

 private:
  std::vector<const TrajectorySample*> order_;
  std::vector<std::string> markers_;
  size_t frames_ = 0;
  bool any_filled_ = false;
};

// The sequence frame by frame: visit(time, row), where row[i] is the sample
// of markers()[i] at that time or nullptr (a second sample of one marker at
// one time is passed over).
using FrameVisitor = std::function<bool(double time_s, const std::vector<const TrajectorySample*>& row)>;
bool ForEachFrame(const TrajectorySequence& samples, const FrameVisitor& visit, std::string* error);

}  // namespace dltsync
