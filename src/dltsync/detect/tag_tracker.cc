#include "dltsync/detect/tag_tracker.h"

#include <algorithm>
#include <cmath>

#include "dltsync/core/check.h"
#include "dltsync/core/parallel.h"
#include "dltsync/detect/edge_refine.h"
#include "dltsync/detect/plate_overlap.h"
#include "dltsync/detect/tag_homography.h"
#include "dltsync/detect/tag_model_fit.h"

namespace dltsync {

TagTrackerOptions ForFields(TagTrackerOptions o) {
  o.detector.quad_decimate = std::max(1.0f, o.detector.quad_decimate / 2);
  o.full_frame_decimate = std::max(1.0f, o.full_frame_decimate / 2);
  o.min_decimated_tag_px *= 2;
  // Consecutive fields sample alternate rows: a still tag's given corners
  // and their shift from its pattern's fit differ from one to the next (on
  // the evaluation's interlaced trials, shifts carried across fields left
  // 0.044-0.055 px of pixel noise, a fit in every field 0.027-0.035).
  o.still_refit_frames = 1;
  return o;
}

TagTracker::TagTracker(const TagTrackerOptions& options)
    : options_(options), family_(options.detector.family), changes_(options.search_min_change_grey) {
  // Both divide a size: the searches' decimations (FirstSearchPieces, Track).
  DLTSYNC_CHECK(options.min_searched_tag_px > 0) << "min_searched_tag_px " << options.min_searched_tag_px;
  DLTSYNC_CHECK(options.first_search_overlap_px >= 0) << "first_search_overlap_px " << options.first_search_overlap_px;
  // Only the detectors used are made (each has libapriltag's state; the
  // family's 36.5 MB decoding table is one for the process: apriltag_detector.cc).
  if (!options.tracking) {
    whole_frame_detector_ = std::make_unique<AprilTagDetector>(options.detector);
    return;
  }
  AprilTagOptions single = options.detector;
  single.threads = 1;
  for (int i = 0; i < std::max({1, options_.detector.threads, options_.first_search_workers}); ++i)
    region_detectors_.push_back(std::make_unique<AprilTagDetector>(single));
}

bool TagTracker::ok() const {
  return whole_frame_detector_ ? whole_frame_detector_->ok() : region_detectors_.front()->ok();
}

namespace {

// The bounding box of a tag's quad, px.
void QuadBounds(const TagDetection& d, Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
  *lo = *hi = d.corners_px[0];
  for (const Eigen::Vector2d& c : d.corners_px) *lo = lo->cwiseMin(c), *hi = hi->cwiseMax(c);
}

}  // namespace

TagTracker::Region TagTracker::RegionAround(const GrayView& image, const Eigen::Vector2d& centre,
                                            const TagDetection& last, double uncertainty_px) const {
  Eigen::Vector2d lo, hi;
  QuadBounds(last, &lo, &hi);
  const double size = std::max(last.size_px, 8.0);
  const double margin = options_.region_margin_px + options_.region_margin_tag_fraction * size + 2.0 * uncertainty_px;
  lo += centre - last.centre_px - Eigen::Vector2d::Constant(margin);
  hi += centre - last.centre_px + Eigen::Vector2d::Constant(margin);
  return {std::max(0, static_cast<int>(std::floor(lo.x()))),
          std::max(0, static_cast<int>(std::floor(lo.y()))),
          std::min(image.width, static_cast<int>(std::ceil(hi.x())) + 1),
          std::min(image.height, static_cast<int>(std::ceil(hi.y())) + 1),
          size >= 2 * options_.min_decimated_tag_px ? 2.0f : 1.0f,
          options_.detector.min_white_black_diff};
}

std::vector<std::vector<TagDetection>> TagTracker::DetectInRegions(const GrayView& image,
                                                                   const std::vector<Region>& regions) {
  std::vector<std::vector<TagDetection>> results(regions.size());
  ParallelFor(
      regions.size(),
      [&](size_t i, unsigned worker) {
        const Region& r = regions[i];
        results[i] = region_detectors_[worker]->DetectInRegion(image, r.u0, r.v0, r.u1 - r.u0, r.v1 - r.v0, r.decimate,
                                                               r.min_white_black_diff);
      },
      workers_);
  return results;
}

namespace {

bool SamePlace(const TagDetection& a, const TagDetection& b) {
  return (a.centre_px - b.centre_px).norm() < 0.5 * std::max(a.size_px, b.size_px);
}

}  // namespace

std::map<int, std::vector<TagDetection>> TagTracker::PlacesOfEachId(
    const std::vector<std::vector<TagDetection>>& results, size_t searches) {
  std::map<int, std::vector<TagDetection>> places;
  for (size_t i = 0; i < searches; ++i)
    for (const TagDetection& d : results[i]) {
      auto& seen = places[d.id];
      // The strips overlap: a tag found in two of them is one place.
      if (std::none_of(seen.begin(), seen.end(), [&](const TagDetection& p) { return SamePlace(p, d); }))
        seen.push_back(d);
    }
  return places;
}

std::map<int, TagDetection> TagTracker::Remeasure(const GrayView& image,
                                                  const std::map<int, Eigen::Vector2d>& predicted) {
  // One after another on this thread: a tag takes about 15 us, less than
  // starting a thread (core/parallel.h), and while a video decodes ahead on
  // the other core a second thread here was slower, not faster (0.33 s
  // against 0.19 s over 500 frames of 25 tags).
  std::map<int, TagDetection> remeasured;
  if (!options_.remeasure_tracked) return remeasured;
  for (const auto& [id, t] : tracks_) {
    if (t.missing != 0) continue;  // followed into the last frame only
    std::array<Eigen::Vector2d, 4> corners = t.last.corners_px;
    for (Eigen::Vector2d& c : corners) c += predicted.at(id) - t.last.centre_px;
    RemeasureOptions o;
    o.search_px = options_.remeasure_margin_px + 2.0 * t.prediction_error_px;
    o.max_bit_errors = options_.detector.max_bits_corrected;
    o.min_decision_margin = options_.detector.min_decision_margin;
    const TagPattern& pattern = patterns_.at(id);
    TagDetection found;
    if (!RemeasureTag(image, corners, pattern, o, &found)) continue;
    SquareRefinement refined;
    if (options_.detector.centres == TagCentres::kCoverage &&
        RefineSquareByEdgeCoverage(image, found.corners_px, pattern.width_at_border, EdgeRefineOptions{}, &refined)) {
      found.corners_px = refined.corners_px;
      found.centre_px = refined.centre_px;
      found.coverage_refined = true;
    }
    found.remeasured = true;
    remeasured[id] = found;
  }
  remeasured_ += static_cast<long long>(remeasured.size());
  return remeasured;
}

bool TagTracker::CarriesShift(const TagDetection* neighbour, const TagDetection& d) const {
  // libapriltag's corners and the re-measure's differ by up to 0.15 px on a
  // drawn still tag: a shift from one's is not the other's.
  return neighbour && neighbour->model_fit_age >= 0 && neighbour->model_fit_age + 1 < options_.still_refit_frames &&
         neighbour->remeasured == d.remeasured;
}

TagTracker::PatternUse TagTracker::PatternUseFor(double motion_px, const TagDetection* neighbour,
                                                 const TagDetection& d) const {
  switch (options_.detector.centres) {
    case TagCentres::kModel:
      return PatternUse::kFit;
    case TagCentres::kModelWhereMoving:
      // A tag not tracked (an id at two places: NaN) is fitted as a moving one.
      if (!(motion_px < options_.model_min_motion_px)) return PatternUse::kFit;
      return CarriesShift(neighbour, d) ? PatternUse::kCarry : PatternUse::kFit;
    default:
      return PatternUse::kNone;
  }
}

void TagTracker::CarryShift(const TagDetection& neighbour, TagDetection* d) {
  for (int k = 0; k < 4; ++k) d->corners_px[k] += neighbour.model_shift_px[k];
  d->centre_px = MapPoint(TagToImage(d->corners_px), 0.0, 0.0);
  d->model_shift_px = neighbour.model_shift_px;
  d->blur_px2 = neighbour.blur_px2;
  d->model_fit_age = neighbour.model_fit_age + 1;
  ++model_shifts_carried_;
}

void TagTracker::FitModel(const GrayView& image, double motion_px, const TagDetection* neighbour, TagDetection* d) {
  const PatternUse use = PatternUseFor(motion_px, neighbour, *d);
  if (use == PatternUse::kCarry) CarryShift(*neighbour, d);
  if (use != PatternUse::kFit) return;
  // An id given at two places (never tracked) has no pattern yet.
  auto pattern = patterns_.find(d->id);
  if (pattern == patterns_.end()) pattern = patterns_.emplace(d->id, PatternOf(family_, d->id)).first;
  // From the blur and the shift the track's last fit found (or carried): a
  // moving tag's change little from frame to frame.
  TagModelFitOptions o;
  if (const auto t = tracks_.find(d->id); t != tracks_.end() && t->second.last.model_fit_age >= 0) {
    o.starting_blur_px2 = t->second.last.blur_px2;
    o.starting_shift_px = t->second.last.model_shift_px;
  }
  TagModelFit fit;
  if (!FitTagModel(image, d->corners_px, pattern->second, o, &fit)) return;
  for (int k = 0; k < 4; ++k) d->model_shift_px[k] = fit.corners_px[k] - d->corners_px[k];
  d->corners_px = fit.corners_px;
  d->centre_px = fit.centre_px;
  d->model_fit_age = 0;
  d->blur_px2 = fit.blur_px2;
  ++model_fits_;
}

void TagTracker::FitModelFromTrack(const GrayView& image, TagDetection* d) {
  const auto t = tracks_.find(d->id);
  if (t == tracks_.end()) return FitModel(image, kNotKnown, nullptr, d);
  const double motion = (d->centre_px - t->second.last.centre_px).norm() / (1 + t->second.missing);
  FitModel(image, motion, &t->second.last, d);
}

void TagTracker::Seed(const TagDetection& d, double time_s) {
  tracks_[d.id] = {d, Eigen::Vector2d::Zero(), time_s, 0.5 * d.size_px, 0};
  if (!patterns_.count(d.id)) patterns_[d.id] = PatternOf(family_, d.id);
  largest_tag_px_ = std::max(largest_tag_px_, d.size_px);
  smallest_tag_px_ = std::min(smallest_tag_px_, d.size_px);
}

std::vector<TagDetection> TagTracker::WhollyInView(std::vector<TagDetection> found, const GrayView& image) {
  std::stable_sort(found.begin(), found.end(),
                   [](const TagDetection& a, const TagDetection& b) { return a.id < b.id; });
  if (options_.keep_overlapping_plates) return found;
  const std::vector<bool> flagged = PlatesNotWhollyInView(found, family_, image);
  std::vector<TagDetection> kept;
  for (size_t i = 0; i < found.size(); ++i)
    if (!flagged[i]) kept.push_back(found[i]);
  overlapping_left_out_ += static_cast<long long>(found.size() - kept.size());
  return kept;
}

std::vector<TrackedFrame> TagTracker::Process(const SharedGray& image, double time_s) {
  if (!options_.tracking) {
    ++full_frame_passes_;
    return {{frame_++, WhollyInView(whole_frame_detector_->Detect(image.view), image.view)}};
  }
  std::vector<TagDetection> found_anew;
  HeldFrame now{frame_, time_s, image.Kept(), Track(image.view, time_s, &found_anew)};
  LookBack(std::move(found_anew), time_s);
  held_.push_back(std::move(now));
  ++frame_;
  return Release(false);
}

std::vector<TrackedFrame> TagTracker::Finish() { return Release(true); }

std::vector<TrackedFrame> TagTracker::Release(bool finishing) {
  std::vector<TrackedFrame> released;
  const size_t keep = finishing ? 0 : static_cast<size_t>(std::max(1, options_.full_frame_interval));
  while (held_.size() > keep) {
    HeldFrame& f = held_.front();
    released.push_back({f.serial, WhollyInView(std::move(f.detections), f.image.view)});
    held_.pop_front();
  }
  return released;
}

void TagTracker::LookBack(std::vector<TagDetection> found_anew, double time_s) {
  struct Trace {
    TagDetection last;  // its detection in the frame after the one looked at
    double time_s;
    Eigen::Vector2d velocity_px_per_s;
    double uncertainty_px;  // as a track's prediction error; a tag's size at first (no velocity yet)
    TagDetection given;     // that detection as given out (its pattern's fit, or a still tag's carried)
  };
  std::vector<Trace> traces;
  for (const TagDetection& d : found_anew) traces.push_back({d, time_s, Eigen::Vector2d::Zero(), d.size_px, d});
  for (auto held = held_.rbegin(); held != held_.rend() && !traces.empty(); ++held) {
    // A tag this frame already has is where the looking back ends.
    traces.erase(std::remove_if(traces.begin(), traces.end(),
                                [&](const Trace& t) {
                                  return std::any_of(held->detections.begin(), held->detections.end(),
                                                     [&](const TagDetection& d) { return d.id == t.last.id; });
                                }),
                 traces.end());
    const GrayView view = held->image.view;
    std::vector<Region> regions;
    std::vector<Eigen::Vector2d> predicted;
    for (const Trace& t : traces) {
      predicted.push_back(t.last.centre_px + t.velocity_px_per_s * (held->time_s - t.time_s));
      regions.push_back(RegionAround(view, predicted.back(), t.last, t.uncertainty_px));
    }
    roi_passes_ += static_cast<int>(regions.size());
    const std::vector<std::vector<TagDetection>> results = DetectInRegions(view, regions);
    std::vector<Trace> going_on;
    for (size_t i = 0; i < traces.size(); ++i) {
      const TagDetection* nearest = nullptr;
      for (const TagDetection& d : results[i])
        if (d.id == traces[i].last.id &&
            (!nearest || (d.centre_px - predicted[i]).norm() < (nearest->centre_px - predicted[i]).norm()))
          nearest = &d;
      if (!nearest) continue;  // lost: the frames before keep what they have
      const Trace& t = traces[i];
      const double dt = t.time_s - held->time_s;
      const double error = (nearest->centre_px - predicted[i]).norm();
      held->detections.push_back(*nearest);
      FitModel(view, (t.last.centre_px - nearest->centre_px).norm(), &t.given, &held->detections.back());
      going_on.push_back({*nearest, held->time_s,
                          dt > 0 ? Eigen::Vector2d((t.last.centre_px - nearest->centre_px) / dt) : t.velocity_px_per_s,
                          std::max(error, 0.5 * t.uncertainty_px), held->detections.back()});
      ++found_looking_back_;
    }
    traces = std::move(going_on);
  }
}

std::vector<TagTracker::Region> TagTracker::SearchRegions(const GrayView& image) {
  // The first frame (a photo is one) at full resolution and with the
  // detector's min_white_black_diff: small or faint tags that a later search
  // misses are found once, then tracked.
  const float decimate = frame_ == 0
                             ? 1.0f
                             : static_cast<float>(std::clamp(smallest_tag_px_ / options_.min_searched_tag_px, 1.0,
                                                             static_cast<double>(options_.full_frame_decimate)));
  const int flat = frame_ == 0 ? options_.detector.min_white_black_diff : options_.search_min_white_black_diff;
  const Region whole{0, 0, image.width, image.height, decimate, flat};
  std::vector<Region> pieces{whole};
  if (options_.search_min_change_grey > 0) {
    changes_.Look(image);
    if (frame_ > 0 && !tracks_.empty() && !search_saw_repeats_) {
      pieces.clear();
      for (const PixelBox& b : changes_.Changed(static_cast<int>(std::ceil(largest_tag_px_))))
        pieces.push_back({b.u0, b.v0, b.u1, b.v1, decimate, flat});
      MergeOverlapping(&pieces, 0);
      long changed = 0;
      for (const Region& r : pieces) changed += r.area();
      if (changed > kMostOfTheFrame * whole.area()) pieces = {whole};
    }
    for (const Region& r : pieces) changes_.MarkSearched({r.u0, r.v0, r.u1, r.v1});
  }
  for (const Region& r : pieces) searched_px_ += r.area();
  searches_px_ += whole.area();
  std::vector<Region> strips;
  for (const Region& piece : pieces) {
    const std::vector<Region> cut = tracks_.empty() ? FirstSearchPieces(piece) : StripsOf(piece);
    strips.insert(strips.end(), cut.begin(), cut.end());
  }
  return strips;
}

std::vector<TagTracker::Region> TagTracker::StripsOf(const Region& box) const {
  // Overlapping by 0.75 of the largest tag seen (so that each tag of that
  // size lies whole in one), or one piece where the overlaps would make
  // most of the strips.
  const int overlap = static_cast<int>(std::ceil(std::max(32.0, 0.75 * largest_tag_px_)));
  const int height = box.v1 - box.v0;
  const int n = height < 4 * overlap ? 1 : std::max(1, options_.detector.threads);
  const int rows = (height + n - 1) / n;
  std::vector<Region> strips;
  for (int k = 0; k < n; ++k)
    strips.push_back({box.u0, std::max(box.v0, box.v0 + k * rows - overlap), box.u1,
                      std::min(box.v1, box.v0 + (k + 1) * rows + overlap), box.decimate, box.min_white_black_diff});
  return strips;
}

std::vector<TagTracker::Region> TagTracker::FirstSearchPieces(const Region& box) const {
  // The strips start on a row where libapriltag's threshold tiles (4
  // decimated rows) fall as in the whole box at decimation 1, 1.5 or 2
  // (every 24 rows), so that a tag inside a strip is found as in one piece.
  constexpr int kTileAlignedRows = 24;
  const int overlap = (options_.first_search_overlap_px + kTileAlignedRows - 1) / kTileAlignedRows * kTileAlignedRows;
  const float coarse = std::floor(static_cast<float>(overlap / (2 * options_.min_searched_tag_px)));
  const int height = box.v1 - box.v0;
  if (overlap <= 0 || coarse <= box.decimate || height < 4 * overlap) return {box};
  const int middle = box.v0 + (height / 2) / kTileAlignedRows * kTileAlignedRows;
  Region top = box, bottom = box, whole = box;
  top.v1 = middle + overlap;
  bottom.v0 = middle - overlap;
  whole.decimate = coarse;
  // The strips first: a tag both find keeps the strip's full-resolution quad
  // (PlacesOfEachId keeps the first), from which its region is searched.
  return {top, bottom, whole};
}

void TagTracker::MergeOverlapping(std::vector<Region>* regions, size_t first) {
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t a = first; a < regions->size() && !merged; ++a)
      for (size_t b = a + 1; b < regions->size() && !merged; ++b) {
        const Region& x = (*regions)[a];
        const Region& y = (*regions)[b];
        const Region both = {std::min(x.u0, y.u0),
                             std::min(x.v0, y.v0),
                             std::max(x.u1, y.u1),
                             std::max(x.v1, y.v1),
                             std::min(x.decimate, y.decimate),
                             std::min(x.min_white_black_diff, y.min_white_black_diff)};
        if (x.u0 < y.u1 && y.u0 < x.u1 && x.v0 < y.v1 && y.v0 < x.v1 && both.area() <= x.area() + y.area()) {
          (*regions)[a] = both;
          regions->erase(regions->begin() + static_cast<long>(b));
          merged = true;
        }
      }
  }
}

void TagTracker::KeepNearest(const std::vector<std::vector<TagDetection>>& lists, size_t first,
                             const std::map<int, Eigen::Vector2d>& predicted, std::map<int, TagDetection>* best) {
  for (size_t i = first; i < lists.size(); ++i)
    for (const TagDetection& d : lists[i]) {
      const auto p = predicted.find(d.id);
      if (p == predicted.end()) continue;
      const auto it = best->find(d.id);
      if (it == best->end() || (d.centre_px - p->second).norm() < (it->second.centre_px - p->second).norm())
        (*best)[d.id] = d;
    }
}

std::vector<TagDetection> TagTracker::SeedFromSearch(const GrayView& image, double time_s,
                                                     const std::vector<std::vector<TagDetection>>& results,
                                                     size_t searches, std::map<int, Eigen::Vector2d>* predicted,
                                                     std::map<int, TagDetection>* best,
                                                     std::vector<TagDetection>* found_anew) {
  std::vector<TagDetection> repeated;  // ids the search saw at two places or more
  std::vector<int> seeded_ids;         // found by it, not by their track
  std::vector<Region> seeded;
  for (auto& [id, places] : PlacesOfEachId(results, searches)) {
    // Where its track has it, when the search found it elsewhere only.
    const auto tracked = best->find(id);
    if (tracked != best->end() && std::none_of(places.begin(), places.end(),
                                               [&](const TagDetection& p) { return SamePlace(p, tracked->second); }))
      places.push_back(tracked->second);
    if (places.size() > 1) {
      // Which one a track would follow cannot be told: every place is
      // given, none is tracked (consumers leave the id out of the frame).
      repeated.insert(repeated.end(), places.begin(), places.end());
      tracks_.erase(id);
      best->erase(id);
      continue;
    }
    const TagDetection& d = places.front();
    if (!best->count(id)) {
      seeded_ids.push_back(id);
      Seed(d, time_s);
      (*predicted)[d.id] = d.centre_px;
      seeded.push_back(RegionAround(image, d.centre_px, d, 0.0));
    }
  }
  roi_passes_ += static_cast<int>(seeded.size());
  KeepNearest(DetectInRegions(image, seeded), 0, *predicted, best);
  for (const TagDetection& d : repeated) best->erase(d.id);  // a region may have found one of them
  found_anew->clear();
  for (const int id : seeded_ids)
    if (best->count(id)) found_anew->push_back(best->at(id));
  return repeated;
}

void TagTracker::ForgetSearched(const TagDetection& last) {
  // A dropped track's tag may still be there, behind something that has
  // gone, or unmeasurable for a while: the next search covers its place
  // whether it changed or not, and the look-back follows it to where the
  // track was lost.
  Eigen::Vector2d lo, hi;
  QuadBounds(last, &lo, &hi);
  changes_.Forget({static_cast<int>(std::floor(lo.x())), static_cast<int>(std::floor(lo.y())),
                   static_cast<int>(std::ceil(hi.x())) + 1, static_cast<int>(std::ceil(hi.y())) + 1});
}

std::vector<TagDetection> TagTracker::UpdateTracks(const std::map<int, TagDetection>& best,
                                                   const std::map<int, Eigen::Vector2d>& predicted, double time_s) {
  std::vector<TagDetection> found;
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    TrackState& t = it->second;
    const auto b = best.find(it->first);
    if (b != best.end()) {
      const double dt = time_s - t.time_s;
      const double error = (b->second.centre_px - predicted.at(it->first)).norm();
      t.prediction_error_px = std::max(error, 0.5 * t.prediction_error_px);
      if (t.missing == 0 && dt > 0) t.velocity_px_per_s = (b->second.centre_px - t.last.centre_px) / dt;
      t.last = b->second;
      t.time_s = time_s;
      t.missing = 0;
      largest_tag_px_ = std::max(largest_tag_px_, t.last.size_px);
      smallest_tag_px_ = std::min(smallest_tag_px_, t.last.size_px);
      found.push_back(b->second);
      ++it;
    } else if (++t.missing > options_.max_missing_frames) {
      ForgetSearched(t.last);
      it = tracks_.erase(it);
    } else {
      ++it;
    }
  }
  return found;
}

std::vector<TagDetection> TagTracker::Track(const GrayView& image, double time_s,
                                            std::vector<TagDetection>* found_anew) {
  // The work: on every full_frame_interval-th frame (or while nothing is
  // tracked) the whole frame in strips; each tag followed into the last
  // frame re-measured at its prediction; one region per other track around
  // its prediction, overlapping regions merged (fewer calls). The strips and
  // regions are shared out between the workers.
  std::vector<Region> regions;
  workers_ = static_cast<unsigned>(tracks_.empty() ? region_detectors_.size() : std::max(1, options_.detector.threads));
  const bool search_frame = frame_ % std::max(1, options_.full_frame_interval) == 0 || tracks_.empty();
  if (search_frame) {
    ++full_frame_passes_;
    regions = SearchRegions(image);
  }
  const size_t searches = regions.size();
  std::map<int, Eigen::Vector2d> predicted;
  for (const auto& [id, t] : tracks_) predicted[id] = t.last.centre_px + t.velocity_px_per_s * (time_s - t.time_s);
  const std::map<int, TagDetection> remeasured = Remeasure(image, predicted);
  for (const auto& [id, t] : tracks_) {
    if (remeasured.count(id) || (LeftToTheSearches(t) && !search_frame)) continue;
    const double uncertainty =
        std::min(t.prediction_error_px * (1 + t.missing), options_.max_uncertainty_tags * t.last.size_px);
    const Region r = RegionAround(image, predicted[id], t.last, uncertainty);
    if (r.u0 < r.u1 && r.v0 < r.v1) regions.push_back(r);
  }
  MergeOverlapping(&regions, searches);
  roi_passes_ += static_cast<int>(regions.size() - searches);
  const std::vector<std::vector<TagDetection>> results = DetectInRegions(image, regions);
  // A tag may show in another's region too: keep each id's detection nearest
  // its own prediction; a re-measured one is as accurate, and where its
  // track predicted it.
  std::map<int, TagDetection> best;
  KeepNearest(results, searches, predicted, &best);
  for (const auto& [id, d] : remeasured) best[id] = d;
  // The search's new tags (and tracked ones their region missed) are
  // measured by a region pass of their own, in this frame.
  std::vector<TagDetection> repeated;
  if (searches > 0) {
    repeated = SeedFromSearch(image, time_s, results, searches, &predicted, &best, found_anew);
    search_saw_repeats_ = !repeated.empty();
  }
  // A track found again after frames its region was not searched in looks
  // back through them, as a tag found anew does.
  for (const auto& [id, d] : best)
    if (const auto t = tracks_.find(id); t != tracks_.end() && LeftToTheSearches(t->second)) found_anew->push_back(d);
  // Every detection of the frame, however found, measured alike.
  for (auto& [id, d] : best) FitModelFromTrack(image, &d);
  for (TagDetection& d : repeated) FitModel(image, kNotKnown, nullptr, &d);
  std::vector<TagDetection> found = UpdateTracks(best, predicted, time_s);
  found.insert(found.end(), repeated.begin(), repeated.end());  // sorted by id on release
  return found;
}

}  // namespace dltsync
