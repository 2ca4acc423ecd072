// How FindOffsets reads the cameras (core/camera_source.h): a camera whose
// recording is no longer than options.sync_span_s is read and fitted once,
// whole, and kept; a longer one is read in the parts each stage asks for,
// with kSplineContextS of samples beyond each end so that its splines there
// are those of the whole track.
#pragma once

#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "dltsync/core/camera_source.h"
#include "dltsync/sync/objective.h"
#include "dltsync/sync/offset_search.h"

namespace dltsync {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSplineContextS = 1.0;

class SyncLoader {
 public:
  SyncLoader(const CameraSource& source, const SyncOptions& options) : source_(source), options_(options) {
    whole_data_.resize(source.size());
    whole_fit_.resize(source.size());
  }
  bool IsWhole(int c) const {
    const CameraData& e = source_.Extent(c);
    return e.last_time_s - e.first_time_s <= options_.sync_span_s;
  }
  bool Load(int c, const std::vector<TimeInterval>& intervals, std::shared_ptr<const CameraData>* out,
            std::string* error) {
    if (!IsWhole(c)) return source_.Load(c, intervals, nullptr, out, error);
    if (!whole_data_[c] && !source_.LoadWhole(c, &whole_data_[c], error)) return false;
    *out = whole_data_[c];
    return true;
  }
  // The splines of `data`'s moving markers (set_moving first).
  std::shared_ptr<const FittedCamera> Fit(int c, const CameraData& data) {
    if (IsWhole(c) && whole_fit_[c]) return whole_fit_[c];
    auto fit = std::make_shared<FittedCamera>();
    for (const Track& t : data.tracks) fit->markers.push_back(t.marker);
    fit->splines = FitTrackSplines(data, options_.splines, &moving_, options_.spline_cache, c, IsWhole(c));
    if (IsWhole(c)) {
      whole_fit_[c] = fit;
      whole_data_[c].reset();  // the splines are what is needed from now on
    }
    return fit;
  }
  bool LoadFitted(int c, const std::vector<TimeInterval>& intervals, std::shared_ptr<const FittedCamera>* out,
                  std::string* error) {
    if (IsWhole(c) && whole_fit_[c]) {
      *out = whole_fit_[c];
      return true;
    }
    std::shared_ptr<const CameraData> data;
    if (!Load(c, intervals, &data, error)) return false;
    *out = Fit(c, *data);
    return true;
  }
  void set_moving(std::set<std::string> moving) { moving_ = std::move(moving); }

 private:
  const CameraSource& source_;
  const SyncOptions& options_;
  std::set<std::string> moving_;
  std::vector<std::shared_ptr<const CameraData>> whole_data_;
  std::vector<std::shared_ptr<const FittedCamera>> whole_fit_;
};

// The reference windows as camera times t = (t_ref - offset) / rate, each
// widened by margin_s.
std::vector<TimeInterval> MappedWindows(const std::vector<TimeInterval>& windows, const ClockMapping& map,
                                        double margin_s);

// The reference's windows (its whole recording when it is short), and every
// other camera over the same times of its own clock: enough to tell which
// markers move, and which the cameras share. *static_markers: those left
// out because they stand still.
bool BuildSearchScene(const CameraSource& source, const std::vector<Dlt>& dlts, const SyncOptions& options,
                      const std::vector<TimeInterval>& windows, SyncLoader* loader, SyncScene* scene,
                      int* static_markers, std::string* error);

// Every camera other than the reference read around the reference windows
// at its mapping (for the joint stages and the final slices).
bool AttachAtMappings(const CameraSource& source, const std::vector<ClockMapping>& maps,
                      const std::vector<TimeInterval>& windows, const SyncOptions& options, SyncLoader* loader,
                      SyncScene* scene, std::string* error);

}  // namespace dltsync
