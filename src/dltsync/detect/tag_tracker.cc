#include "dltsync/detect/tag_tracker.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

namespace dltsync {

TagTracker::TagTracker(const TagTrackerOptions& options) : options_(options), detector_(options.detector) {
  AprilTagOptions single = options.detector;
  single.threads = 1;
  for (int i = 0; i < std::max(1, options.detector.threads); ++i)
    region_detectors_.push_back(std::make_unique<AprilTagDetector>(single));
}

std::vector<TagDetection> TagTracker::Process(const GrayView& image, double time_s) {
  std::vector<TagDetection> found;
  if (!options_.tracking) {
    ++full_frame_passes_;
    ++frame_;
    return detector_.Detect(image);
  }
  const bool full_pass = frame_ % options_.full_frame_interval == 0 || lost_since_full_pass_ || tracks_.empty();
  if (full_pass) {
    ++full_frame_passes_;
    lost_since_full_pass_ = false;
    // The coarse pass only finds tags; the ROI pass below measures them.
    for (const TagDetection& d :
         detector_.DetectInRegion(image, 0, 0, image.width, image.height, options_.full_frame_decimate)) {
      auto it = tracks_.find(d.id);
      if (it == tracks_.end() || (it->second.centre - d.centre_px).norm() > 2 * std::max(it->second.size_px, 4.0))
        tracks_[d.id] = {d.centre_px, Eigen::Vector2d::Zero(), d.size_px, time_s, 0};
    }
  }
  // One region per track around its prediction, overlapping regions merged
  // (fewer calls); a tag may show in another's region too: keep each id's
  // detection nearest its own prediction.
  std::map<int, Eigen::Vector2d> predicted;
  std::vector<Region> regions;
  for (auto& [id, t] : tracks_) {
    const double dt = time_s - t.time_s;
    const Eigen::Vector2d p = t.centre + t.velocity_px_per_s * dt;
    predicted[id] = p;
    const double motion = (t.velocity_px_per_s * dt).norm();
    const int half =
        static_cast<int>(std::ceil(options_.roi_half_width_tags * std::max(t.size_px, 8.0) + 0.5 * motion + 4));
    Region r{std::max(0, static_cast<int>(p.x()) - half), std::max(0, static_cast<int>(p.y()) - half),
             std::min(image.width, static_cast<int>(p.x()) + half + 1),
             std::min(image.height, static_cast<int>(p.y()) + half + 1)};
    if (r.u0 < r.u1 && r.v0 < r.v1) regions.push_back(r);
  }
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t a = 0; a < regions.size() && !merged; ++a)
      for (size_t b = a + 1; b < regions.size() && !merged; ++b) {
        const Region& x = regions[a];
        const Region& y = regions[b];
        if (x.u0 < y.u1 && y.u0 < x.u1 && x.v0 < y.v1 && y.v0 < x.v1) {
          regions[a] = {std::min(x.u0, y.u0), std::min(x.v0, y.v0), std::max(x.u1, y.u1), std::max(x.v1, y.v1)};
          regions.erase(regions.begin() + static_cast<long>(b));
          merged = true;
        }
      }
  }
  roi_passes_ += static_cast<int>(regions.size());
  std::vector<std::vector<TagDetection>> results(regions.size());
  std::atomic<size_t> next{0};
  const auto work = [&](AprilTagDetector* detector) {
    for (size_t i = next++; i < regions.size(); i = next++)
      results[i] = detector->DetectInRegion(image, regions[i].u0, regions[i].v0, regions[i].u1 - regions[i].u0,
                                            regions[i].v1 - regions[i].v0, options_.roi_decimate);
  };
  std::vector<std::thread> workers;
  for (size_t w = 1; w < region_detectors_.size() && w < regions.size(); ++w)
    workers.emplace_back(work, region_detectors_[w].get());
  work(region_detectors_[0].get());
  for (auto& w : workers) w.join();
  std::map<int, TagDetection> best;
  for (const auto& list : results)
    for (const TagDetection& d : list) {
      const auto p = predicted.find(d.id);
      if (p == predicted.end()) continue;
      auto it = best.find(d.id);
      if (it == best.end() || (d.centre_px - p->second).norm() < (it->second.centre_px - p->second).norm())
        best[d.id] = d;
    }
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    TrackState& t = it->second;
    const auto b = best.find(it->first);
    if (b != best.end()) {
      const double dt = time_s - t.time_s;
      if (t.missing == 0 && dt > 0) t.velocity_px_per_s = (b->second.centre_px - t.centre) / dt;
      t.centre = b->second.centre_px;
      t.size_px = b->second.size_px;
      t.time_s = time_s;
      t.missing = 0;
      found.push_back(b->second);
      ++it;
    } else if (++t.missing > options_.max_missing_frames) {
      it = tracks_.erase(it);
    } else {
      // A tag just lost may have jumped out of its region: look everywhere
      // once, not on every frame it stays hidden.
      if (t.missing == 1 && options_.full_pass_when_lost) lost_since_full_pass_ = true;
      ++it;
    }
  }
  ++frame_;
  std::sort(found.begin(), found.end(), [](const TagDetection& a, const TagDetection& b) { return a.id < b.id; });
  return found;
}

}  // namespace dltsync
