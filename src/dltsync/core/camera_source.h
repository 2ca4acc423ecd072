// Where the stages that need a camera's tracks (synchronisation,
// reconstruction, calibration) get them: from CameraData held in memory, or
// read back by time from a digitised recording spooled to disk
// (io/digitised_spool.h), so that a long recording is never whole in memory.
//
// A load asks for the samples whose time (on that camera's own clock, s)
// lies in any of a set of closed intervals, optionally of some markers only.
// The CameraData it gives carries the whole recording's extent
// (first_time_s, last_time_s, frame_period_s), whatever part it holds.
#pragma once

#include <cstddef>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "dltsync/core/digitised.h"

namespace dltsync {

struct TimeInterval {
  double begin_s = 0.0;
  double end_s = 0.0;  // closed: [begin_s, end_s]
};

// Sorted, with overlapping or touching intervals merged.
std::vector<TimeInterval> MergeIntervals(std::vector<TimeInterval> intervals);

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  virtual size_t size() const = 0;
  // The camera's name and extent; its tracks are named but hold no samples.
  virtual const CameraData& Extent(size_t camera) const = 0;
  // markers == nullptr: every marker. A window with no sample gives a
  // CameraData without tracks (not an error); false only when the data
  // cannot be read.
  virtual bool Load(size_t camera, const std::vector<TimeInterval>& intervals, const std::set<std::string>* markers,
                    std::shared_ptr<const CameraData>* out, std::string* error) const = 0;
  // The first and last time of a sample in [begin_s, end_s]; false when
  // there is none.
  virtual bool SampleTimesIn(size_t camera, double begin_s, double end_s, double* first_s, double* last_s) const = 0;
  // Every sample of the camera.
  bool LoadWhole(size_t camera, std::shared_ptr<const CameraData>* out, std::string* error) const;
};

// One interval of each camera of `base` (which must outlive it), as if the
// recordings were only that: the extent is that of the samples inside.
class CamerasWithin : public CameraSource {
 public:
  CamerasWithin(const CameraSource& base, std::vector<TimeInterval> within);
  size_t size() const override { return base_.size(); }
  const CameraData& Extent(size_t camera) const override { return extents_[camera]; }
  bool Load(size_t camera, const std::vector<TimeInterval>& intervals, const std::set<std::string>* markers,
            std::shared_ptr<const CameraData>* out, std::string* error) const override;
  bool SampleTimesIn(size_t camera, double begin_s, double end_s, double* first_s, double* last_s) const override;

 private:
  const CameraSource& base_;
  std::vector<TimeInterval> within_;
  std::vector<CameraData> extents_;
};

// Cameras already in memory (they must outlive the source). A load that
// covers a whole recording, every marker, shares the camera instead of
// copying it.
class CamerasInMemory : public CameraSource {
 public:
  explicit CamerasInMemory(const std::vector<CameraData>& cameras);
  size_t size() const override { return cameras_.size(); }
  const CameraData& Extent(size_t camera) const override { return extents_[camera]; }
  bool Load(size_t camera, const std::vector<TimeInterval>& intervals, const std::set<std::string>* markers,
            std::shared_ptr<const CameraData>* out, std::string* error) const override;
  bool SampleTimesIn(size_t camera, double begin_s, double end_s, double* first_s, double* last_s) const override;

 private:
  const std::vector<CameraData>& cameras_;
  std::vector<CameraData> extents_;
};

// The extent of camera (name, times, period) with named, empty tracks.
CameraData ExtentOf(const CameraData& camera);

}  // namespace dltsync
