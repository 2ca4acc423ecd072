#include "dltsync/detect/tag_tracker.h"

#include <algorithm>
#include <cmath>

namespace dltsync {

TagTracker::TagTracker(const TagTrackerOptions& options) : options_(options), detector_(options.detector) {}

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
    for (const TagDetection& d : detector_.DetectInRegion(image, 0, 0, image.width, image.height,
                                                          options_.full_frame_decimate)) {
      auto it = tracks_.find(d.id);
      if (it == tracks_.end() || (it->second.centre - d.centre_px).norm() > 2 * std::max(it->second.size_px, 4.0))
        tracks_[d.id] = {d.centre_px, Eigen::Vector2d::Zero(), d.size_px, time_s, 0};
    }
  }
  // One ROI per track around its prediction; a tag may show in another's ROI
  // too: keep each id's detection nearest its own prediction.
  std::map<int, TagDetection> best;
  for (auto& [id, t] : tracks_) {
    const double dt = time_s - t.time_s;
    const Eigen::Vector2d predicted = t.centre + t.velocity_px_per_s * dt;
    const double motion = (t.velocity_px_per_s * dt).norm();
    const int half = static_cast<int>(std::ceil(options_.roi_half_width_tags * std::max(t.size_px, 8.0) + 0.5 * motion + 4));
    ++roi_passes_;
    for (const TagDetection& d : detector_.DetectInRegion(image, static_cast<int>(predicted.x()) - half,
                                                          static_cast<int>(predicted.y()) - half, 2 * half + 1,
                                                          2 * half + 1, options_.roi_decimate)) {
      if (d.id != id) continue;
      auto it = best.find(id);
      if (it == best.end() || (d.centre_px - predicted).norm() < (it->second.centre_px - predicted).norm())
        best[id] = d;
    }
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
      if (t.missing == 1) lost_since_full_pass_ = true;
      ++it;
    }
  }
  ++frame_;
  std::sort(found.begin(), found.end(), [](const TagDetection& a, const TagDetection& b) { return a.id < b.id; });
  return found;
}

}  // namespace dltsync
