#include "dltsync/detect/blob_tracker.h"

#include <algorithm>
#include <limits>

#include "dltsync/detect/assignment.h"

namespace dltsync {

Eigen::Vector2d BlobTracker::Track::Predict(double t) const {
  if (observations < 2 || !(last_t > previous_t)) return last;
  return last + (last - previous) * (t - last_t) / (last_t - previous_t);
}

BlobTracker::BlobTracker(const BlobTrackerOptions& options) : options_(options) {}

std::vector<BlobFrame> BlobTracker::Process(const GrayView& image, double time_s) {
  std::vector<HeldRow> rows = Match(image, time_s);
  held_.push_back({serial_++, std::move(rows)});
  // A first step is confirmed by its track's next match (a third
  // observation, in this frame or after frames missed), refuted when the
  // track ended first.
  for (HeldFrame& f : held_)
    std::erase_if(f.rows, [&](HeldRow& h) {
      if (!h.first_step) return false;
      const auto track =
          std::find_if(tracks_.begin(), tracks_.end(), [&](const Track& t) { return t.id == h.track_id; });
      if (track == tracks_.end()) return true;
      h.first_step = track->observations <= 2;
      return false;
    });
  std::vector<BlobFrame> out;
  while (!held_.empty() && std::none_of(held_.front().rows.begin(), held_.front().rows.end(),
                                        [](const HeldRow& h) { return h.first_step; })) {
    out.push_back(Release(&held_.front()));
    held_.pop_front();
  }
  return out;
}

std::vector<BlobFrame> BlobTracker::Finish() {
  // First steps still unconfirmed at the end are dropped.
  std::vector<BlobFrame> out;
  for (HeldFrame& f : held_) {
    std::erase_if(f.rows, [](const HeldRow& h) { return h.first_step; });
    out.push_back(Release(&f));
  }
  held_.clear();
  return out;
}

BlobFrame BlobTracker::Release(HeldFrame* f) {
  BlobFrame frame{f->serial, {}};
  for (HeldRow& h : f->rows) frame.blobs.push_back(std::move(h.row));
  return frame;
}

std::vector<BlobTracker::HeldRow> BlobTracker::Match(const GrayView& image, double time_s) {
  std::vector<Blob> blobs = DetectBlobs(image, options_.blobs);
  // Top to bottom, then left to right: the order new names are given in.
  std::sort(blobs.begin(), blobs.end(), [](const Blob& a, const Blob& b) {
    return a.centre_px.y() != b.centre_px.y() ? a.centre_px.y() < b.centre_px.y() : a.centre_px.x() < b.centre_px.x();
  });
  std::vector<HeldRow> out;
  const double big = std::numeric_limits<double>::max() / 4;
  // A blob much larger than the frame's median is taken for markers merged
  // in the image: it starts no track (its identity is not known).
  std::vector<double> areas;
  for (const Blob& b : blobs) areas.push_back(b.area_px);
  double median_area = 0.0;
  if (!areas.empty()) {
    std::nth_element(areas.begin(), areas.begin() + areas.size() / 2, areas.end());
    median_area = areas[areas.size() / 2];
  }
  const auto merged_at_birth = [&](const Blob& b) { return b.area_px > options_.max_area_ratio * median_area; };
  if (serial_ == 0 && !options_.names.empty()) {
    // The first-frame positions are the first frame's predictions.
    for (const NamedStart& n : options_.names)
      tracks_.push_back({next_id_++, n.name, n.uv_px, n.uv_px, time_s, time_s, 0, 0, 0.0});
  }
  std::vector<int> assigned_blob(tracks_.size(), -1);
  if (!tracks_.empty() && !blobs.empty()) {
    Eigen::MatrixXd cost(tracks_.size(), blobs.size());
    for (size_t i = 0; i < tracks_.size(); ++i) {
      const Track& t = tracks_[i];
      const Eigen::Vector2d p = t.Predict(time_s);
      const bool named_start = t.observations == 0;  // a named first-frame position
      const double gate = named_start          ? options_.gate_px
                          : t.observations < 2 ? options_.first_gate_px
                          : t.missing == 0     ? options_.gate_px + options_.gate_speed_fraction * (p - t.last).norm()
                                               : options_.gate_px + options_.gate_growth_px * t.missing;
      double nearest = big, second = big;
      for (size_t j = 0; j < blobs.size(); ++j) {
        const double d2 = (blobs[j].centre_px - p).squaredNorm();
        const bool merged =
            t.observations > 0 ? blobs[j].area_px > options_.max_area_ratio * t.mean_area : merged_at_birth(blobs[j]);
        cost(i, j) = d2 <= gate * gate && !merged ? d2 : big;
        if (cost(i, j) < nearest)
          second = nearest, nearest = cost(i, j);
        else if (cost(i, j) < second)
          second = cost(i, j);
      }
      // After a gap the prediction has drifted: take a blob back only when
      // it is clearly the nearest, else let the track coast (and end).
      const double ratio = options_.reacquire_distance_ratio;
      if (t.missing > 0 && second < big && second < ratio * ratio * nearest) cost.row(i).setConstant(big);
    }
    assigned_blob = MinCostAssignment(cost, big);
  }
  std::vector<char> blob_taken(blobs.size(), 0);
  for (size_t i = 0; i < tracks_.size(); ++i) {
    Track& t = tracks_[i];
    if (assigned_blob[i] < 0) {
      ++t.missing;
      continue;
    }
    const Blob& b = blobs[assigned_blob[i]];
    blob_taken[assigned_blob[i]] = 1;
    t.previous = t.observations > 0 ? t.last : b.centre_px;
    t.previous_t = t.observations > 0 ? t.last_t : time_s;
    t.last = b.centre_px, t.last_t = time_s;
    t.mean_area = (t.mean_area * t.observations + b.area_px) / (t.observations + 1);
    ++t.observations;
    t.missing = 0;
    out.push_back({t.id, t.observations == 2, {t.name, b}});
  }
  // Tracks missing too long end; unclaimed blobs start tracks (unless the
  // names come from first-frame positions).
  std::erase_if(tracks_, [&](const Track& t) { return t.missing > options_.max_missing_frames; });
  if (options_.names.empty())
    for (size_t j = 0; j < blobs.size(); ++j) {
      if (blob_taken[j] || merged_at_birth(blobs[j])) continue;
      Track t{next_id_++,
              "blob" + std::to_string(next_number_++),
              blobs[j].centre_px,
              blobs[j].centre_px,
              time_s,
              time_s,
              1,
              0,
              blobs[j].area_px};
      tracks_.push_back(t);
      out.push_back({t.id, false, {t.name, blobs[j]}});
    }
  return out;
}

}  // namespace dltsync
