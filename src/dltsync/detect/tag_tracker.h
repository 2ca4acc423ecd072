// Fast AprilTag digitisation of a video. Once a tag is found it is looked
// for next where it is predicted to be (constant velocity): a tag followed
// into the last frame is re-measured at its predicted corners, its edges and
// bits checked against its id (detect/tag_remeasure.h), without a search;
// where that fails, or the tag was missed, libapriltag searches a region of
// interest around the prediction, as small as the tag and the track's
// recent prediction error allow (for a tag missed in more than
// region_every_frame_missing frames, only in the frames of a whole-frame
// search). New and lost tags are found by a coarse search
// (decimated, and blind to flat neighbourhoods: search_min_white_black_diff)
// every full_frame_interval frames of what changed in the frame since it was
// last searched (search_min_change_grey), and of the whole of any
// frame with nothing tracked (the first, a photo, after every tag was lost;
// the first frame, a photo, at full resolution, so that small tags are found);
// a tag found there is then measured by a region pass in the same frame. The
// search is cut into one strip per worker (detector.threads: Digitise uses
// one, the video decoding on the other core) and shared out with the
// regions, each worker a single-threaded detector: libapriltag's own thread
// pool scaled less (1080p at decimation 2: 22.6 ms on one thread, 19.9 ms on
// two) and is not safe (AprilTagOptions::threads). The strips
// overlap by 0.75 of the largest tag seen so far: a tag larger than any
// before it that stands still across a strip boundary can be missed. A
// frame with nothing tracked has no such size yet; its search is cut so
// that tags of any size are found (first_search_overlap_px) and shared out
// over first_search_workers. An id that a search sees at two
// places or more, or at a place other than where its track has it in the
// same frame (a sheet of identical tags, an id printed twice), is given at
// every place, in that frame only, and not tracked: which
// one a track would follow cannot be told (interface.md: consumers leave it
// out of that frame). A tag whose plate is not wholly in view is left out of
// that frame (detect/plate_overlap.h) unless keep_overlapping_plates.
//
// Looking back: a tag that a whole-frame search finds (new, or found again
// after it was lost) was often in view, unfound, in the frames since the
// last search (a small blurred foot that the decimated search misses, a
// plate turning towards the camera). It is followed backwards through them,
// region by region, from its detection, until a frame where it is not
// found. So a frame's detections are final only once the next whole-frame
// search has looked back over it: Process gives each frame back
// full_frame_interval frames late, with those frames held (the decoder's
// luma planes themselves where they are shared, else copies: for the
// default 10, 9 MB at 720p, 21 MB at 1080p), and Finish gives the rest.
#pragma once

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <vector>

#include "dltsync/detect/apriltag_detector.h"
#include "dltsync/detect/changed_area.h"
#include "dltsync/detect/tag_remeasure.h"
#include "dltsync/markers/tag_family.h"

namespace dltsync {

struct TagTrackerOptions {
  AprilTagOptions detector;
  // The whole frame is searched for new tags every this many frames.
  int full_frame_interval = 10;
  // The search of a frame with nothing tracked (the first, a photo, after
  // every tag was lost) is cut into pieces that find tags of any size: two
  // strips at the search's decimation, each reaching first_search_overlap_px
  // past the middle row (a tag up to about twice that tall lies whole in
  // one), and the whole frame at the decimation that leaves a tag of half
  // that size min_searched_tag_px across (the larger tags); 0: one piece.
  // The pieces are shared out over first_search_workers, whatever
  // detector.threads: in detect the decoder has nothing to do meanwhile (the
  // frames it decodes ahead wait for this one); run, digitising two videos
  // side by side, sets 1. The pieces do not depend on the workers, so
  // detect and run, on any machine, find the same tags. On the gym-like
  // 720p clip the first frame's search took about 60 ms in one piece, while
  // the decoder stood idle.
  int first_search_overlap_px = 96;
  int first_search_workers = 2;
  // Decimation of that search: it only finds tags, the region pass then
  // measures them. Less where the smallest tag found so far (the first
  // frame is searched at full resolution) would be under
  // min_searched_tag_px across in the decimated image: libapriltag misses
  // quads much smaller (on a cluttered 720p scene at decimation 2, the 19 px
  // body tags: 788 body-tag detections on cam1 and 911 on cam2, against
  // 846 and 1063 at decimation 1 and 866 and 1068 for a full-resolution
  // search of every frame). At 10 instead of 12, tags of 15-18 px are
  // searched at 1.5: detect 5% faster on the gym-like 720p clip, but 4% of
  // cluttered_circles cam2's body-tag detections lost (detect_speed.md).
  float full_frame_decimate = 2.0f;
  double min_searched_tag_px = 12.0;  // > 0 (the constructor checks it)
  // That search (after the first frame) leaves out the pixels whose
  // neighbourhood spans fewer grey levels than this
  // (AprilTagOptions::min_white_black_diff; the first frame and every region
  // keep the detector's, libapriltag's 5): a noisy or cluttered background
  // is mostly such, and it made most of the search's cost. Measured with
  // libapriltag alone at full resolution on 720p frames of the cluttered and
  // the giant-circles samples: 14-15 ms a frame against 31-41 ms at 5, the
  // same tags found. On those frames and a photo of tags, their contrast
  // scaled down to 0.5-0.07 of itself with noise added, 20 kept every tag of
  // decision margin 15 or more (min_decision_margin) that 5 kept down to a
  // scale of 0.1 (a tag's black and white about 20 grey levels apart), where
  // 30 lost them from a scale of 0.15.
  int search_min_white_black_diff = 20;
  // After the first frame, that search covers only what changed since each
  // part of the frame was last searched (detect/changed_area.h): blocks
  // whose spread moved by more than this many grey levels, or their mean by
  // 3 times this beyond the whole image's change, grown by the largest tag
  // seen so far. The whole frame is searched while nothing is tracked,
  // after a search that saw an id at two places (so that the next sees
  // every place of it), and where the change covers more than
  // kMostOfTheFrame of it. 0: the whole frame at every search.
  double search_min_change_grey = 4.0;
  // A region is searched at decimation 2 when its tag is at least twice this
  // many pixels across (libapriltag finds the quad on the decimated image and
  // refines its edges on the full one), else at full resolution: 4x fewer
  // pixels to segment for tags big enough to keep their accuracy (measured in
  // the closing note of issue 4: 30-60 px tags at 1080p; the 27 px tags of
  // the 720p sample stay at full resolution, where they measure better).
  double min_decimated_tag_px = 15.0;
  // The region around a prediction: the bounding box of the tag's last quad,
  // moved to the prediction and grown on every side by region_margin_px +
  // region_margin_tag_fraction x its size (tag36h11's white border is 1/8 of
  // the black square) + 2 x the track's prediction error (its recent
  // largest) x (1 + frames missed), that last within max_uncertainty_tags.
  double region_margin_px = 3.0;
  double region_margin_tag_fraction = 0.125;
  // The prediction error x (1 + frames missed) is taken as at most this many
  // of the tag's sizes: a tag lost for longer is left to the whole-frame
  // search, which finds it and follows it back. Uncapped, the regions of
  // lost small tags grew over much of a cluttered 720p frame: 4.6 s against
  // 1.3 s to digitise its 150 frames, for the same detections.
  double max_uncertainty_tags = 2.0;
  // A tag followed into the last frame is first re-measured at its
  // predicted corners (detect/tag_remeasure.h), each edge searched within
  // remeasure_margin_px + 2 x its track's prediction error; only where that
  // fails is its region searched by libapriltag. false: every tracked tag's
  // region is searched.
  bool remeasure_tracked = true;
  double remeasure_margin_px = 1.5;
  // Frames a tag may be missing before its track is dropped; a region pass
  // looks for it at its prediction meanwhile. Once dropped, its place is
  // covered by the next search whether it changed or not, which finds it
  // again and follows it back (the look-back). Tried at 5 (602 region
  // passes against 878 on the gym-like 720p clip, the same 12,950
  // detections, detect 1.06-1.07 s against 1.10-1.14 s), not kept: the
  // tumble trials of the accuracy evaluation moved by -0.002 ms on average
  // (5 of 6 further from the truth), the tags found by the look-back
  // instead of their track's region.
  int max_missing_frames = 25;
  // With detector.centres kModelWhereMoving, the pattern is fitted to the
  // tags whose centre moved at least this many pixels from the frame before
  // (after, looking back), px a frame. A still tag's centre moves by its
  // noise, 0.02-0.07 px between frames on the evaluation's H.264 720p.
  double model_min_motion_px = 0.5;
  // The others (still tags) are fitted every this many frames, and carry
  // the last fit's shift from their given corners in between: their
  // centres free of libapriltag's bias as the calibration object needs, at
  // a fraction of the fits. 1: every frame.
  int still_refit_frames = 10;
  // A missing tag's region is searched on every frame while it has been
  // missing for at most this many frames; after that only on the frames of
  // a whole-frame search (every full_frame_interval), and a tag found again
  // there is followed back through the frames it was not looked for in
  // (the look-back). On the gym-like 720p clip 593 regions a video were
  // searched for missing tags (88% of the regions' pixels) and found 62 of
  // them, 56 within 4 frames; at 4, 616 region passes against 878, the
  // same detections but one more (80 moved), run of the pair 1.75 s against
  // 1.95 s. The cost: the tumble trials of the accuracy evaluation moved
  // by -1.2 us on average (5 of 6 further from the truth, 14.6 -> 15.8 us
  // mean |error|; the smoke evaluation 16.1 -> 16.25 us), as when tracks
  // were ended after 5 missed frames; at 10 they moved both ways (15.2 us)
  // but run took 1.95 s.
  int region_every_frame_missing = 4;
  bool tracking = true;  // false: a full-frame pass (at detector.quad_decimate) every frame
  // Give tags whose plate overlaps another's or leaves the image
  // (detect/plate_overlap.h); by default they are left out of the frame's
  // detections, though still followed.
  bool keep_overlapping_plates = false;

  // How many frames a video should be decoded ahead of the tracker
  // (video/decode_ahead.h): a search interval and 6 more, so that decoding
  // goes on through a search (the tracker's work comes in bursts, one every
  // full_frame_interval frames).
  size_t FramesToDecodeAhead() const { return static_cast<size_t>(std::max(full_frame_interval, 1)) + 6; }
};

// The options for images that are fields of interlaced video (half the
// frame's height): a decimation of d in both directions would leave a tag
// 1/(2d) of its height, so every decimation is halved (at least 1) and a
// region is decimated only for a tag twice as large; still tags fitted in
// every field (still_refit_frames 1). Measured on a rendered
// 25i giant-circles pair (720p, 150 fields): 2,722 detections on cam1 with
// the frames' options against 3,959 for libapriltag at full resolution on
// every field.
TagTrackerOptions ForFields(TagTrackerOptions options);

// One frame's detections, in increasing id; serial counts the frames given
// to Process from 0.
struct TrackedFrame {
  int serial = 0;
  std::vector<TagDetection> detections;
};

class TagTracker {
 public:
  // A search of what changed covers the whole frame where the change is
  // more than this share of it (one piece costs less than many).
  static constexpr double kMostOfTheFrame = 0.6;
  explicit TagTracker(const TagTrackerOptions& options);
  bool ok() const;
  // Takes the next frame, at time_s; gives back, in order, the frames whose
  // detections are now final (see "Looking back"; each frame at once
  // without tracking). The frame is held by its owner where it has one,
  // else copied.
  std::vector<TrackedFrame> Process(const SharedGray& image, double time_s);
  // The frames still held, at the end of the video.
  std::vector<TrackedFrame> Finish();

  int full_frame_passes() const { return full_frame_passes_; }
  // Of those searches' frames, the share they covered (1: the whole frame
  // every time).
  double searched_share() const { return searches_px_ > 0 ? static_cast<double>(searched_px_) / searches_px_ : 0.0; }
  int roi_passes() const { return roi_passes_; }
  // Detections left out because their plate was not wholly in view.
  long long overlapping_left_out() const { return overlapping_left_out_; }
  // Tracked tags re-measured at their prediction, without a region pass.
  long long remeasured() const { return remeasured_; }
  // Detections whose corners the pattern model fitted (TagCentres::kModel,
  // kModelWhereMoving).
  long long model_fits() const { return model_fits_; }
  // Detections of still tags that carry a fit's shift (kModelWhereMoving).
  long long model_shifts_carried() const { return model_shifts_carried_; }
  // Detections found by looking back from a whole-frame search.
  long long found_looking_back() const { return found_looking_back_; }

 private:
  struct Region {
    int u0, v0, u1, v1;  // inclusive-exclusive pixel box
    float decimate;
    int min_white_black_diff;
    long area() const { return static_cast<long>(u1 - u0) * (v1 - v0); }
  };
  struct TrackState {
    TagDetection last;  // its last detection
    Eigen::Vector2d velocity_px_per_s;
    double time_s = 0.0;
    // |observed - predicted| centre, px: the largest recent one (halving
    // each frame); a new track starts at half its tag's size.
    double prediction_error_px = 0.0;
    int missing = 0;
  };
  // Missing for longer than region_every_frame_missing: its region is
  // searched only on the frames of a whole-frame search.
  bool LeftToTheSearches(const TrackState& t) const { return t.missing > options_.region_every_frame_missing; }
  // A frame held until no search can look back to it.
  struct HeldFrame {
    int serial = 0;
    double time_s = 0.0;
    SharedGray image;
    std::vector<TagDetection> detections;
  };
  // The current frame's detections (tracked and newly found); *found_anew:
  // those a whole-frame search found that no track followed here.
  std::vector<TagDetection> Track(const GrayView& image, double time_s, std::vector<TagDetection>* found_anew);
  // Follows each of found_anew (seen at time_s) backwards through held_.
  void LookBack(std::vector<TagDetection> found_anew, double time_s);
  // The held frames no search can reach any more (all when finishing).
  std::vector<TrackedFrame> Release(bool finishing);
  // The region where a tag last seen as `last` and predicted at centre is
  // searched.
  Region RegionAround(const GrayView& image, const Eigen::Vector2d& centre, const TagDetection& last,
                      double uncertainty_px) const;
  // Detections in each region, shared out between the region detectors
  // (workers_ of them).
  std::vector<std::vector<TagDetection>> DetectInRegions(const GrayView& image, const std::vector<Region>& regions);
  // The distinct places of each id in the first `searches` results (the
  // whole-frame strips).
  static std::map<int, std::vector<TagDetection>> PlacesOfEachId(const std::vector<std::vector<TagDetection>>& results,
                                                                 size_t searches);
  // The tags followed into the last frame that are re-measured at their
  // predicted centres in this one, by id.
  std::map<int, TagDetection> Remeasure(const GrayView& image, const std::map<int, Eigen::Vector2d>& predicted);
  // The regions of a search for new tags: the whole frame, or what changed
  // in it (search_min_change_grey), cut into strips for the workers.
  std::vector<Region> SearchRegions(const GrayView& image);
  // box cut into one strip per worker (overlapping by 0.75 of the largest
  // tag seen) where it is tall enough.
  std::vector<Region> StripsOf(const Region& box) const;
  // box (a frame with nothing tracked) cut into pieces that find tags of any
  // size (first_search_overlap_px), where it is tall enough.
  std::vector<Region> FirstSearchPieces(const Region& box) const;
  // Merges overlapping regions from `first` on where one box costs no more.
  static void MergeOverlapping(std::vector<Region>* regions, size_t first);
  // Into *best, each id's detection of lists[first...] nearest its
  // predicted centre (ids without a prediction are left out).
  static void KeepNearest(const std::vector<std::vector<TagDetection>>& lists, size_t first,
                          const std::map<int, Eigen::Vector2d>& predicted, std::map<int, TagDetection>* best);
  // Tracks for what the first `searches` results (the whole-frame strips)
  // found and no track did, measured by a region pass each (into *best,
  // *predicted; *found_anew: those found); returns every place of an id
  // seen at two places or more, which is not tracked.
  std::vector<TagDetection> SeedFromSearch(const GrayView& image, double time_s,
                                           const std::vector<std::vector<TagDetection>>& results, size_t searches,
                                           std::map<int, Eigen::Vector2d>* predicted, std::map<int, TagDetection>* best,
                                           std::vector<TagDetection>* found_anew);
  // Each track moved on to its detection in best, or counted missing (and
  // dropped after max_missing_frames, its place then searched again);
  // returns the tracked detections.
  std::vector<TagDetection> UpdateTracks(const std::map<int, TagDetection>& best,
                                         const std::map<int, Eigen::Vector2d>& predicted, double time_s);
  // The next search covers where a dropped track last saw its tag.
  void ForgetSearched(const TagDetection& last);
  // What the pattern does for a detection, given how far its centre moved
  // from the frame before (after, looking back), px (NaN: not known), and
  // its detection there, neighbour (nullptr: none): with kModel d is
  // fitted; with kModelWhereMoving a moving tag is fitted (and one whose
  // motion is not known), and a still one carries its neighbour's fit shift
  // (CarryShift) where CarriesShift, else is fitted anew.
  enum class PatternUse { kNone, kFit, kCarry };
  PatternUse PatternUseFor(double motion_px, const TagDetection* neighbour, const TagDetection& d) const;
  // Whether still d may carry neighbour's shift: it has one, from a fit
  // under still_refit_frames away, and their corners were given alike (both
  // re-measured, or both libapriltag's).
  bool CarriesShift(const TagDetection* neighbour, const TagDetection& d) const;
  // d's corners and centre from its pattern's fit (tag_model_fit.h), unless
  // refused, or moved by its neighbour's, as PatternUseFor says.
  void FitModel(const GrayView& image, double motion_px, const TagDetection* neighbour, TagDetection* d);
  // FitModel with the motion and the neighbour from d's track (none for a
  // tag not tracked; one seeded in this frame has not moved).
  void FitModelFromTrack(const GrayView& image, TagDetection* d);
  // d's corners moved by the shift from the given corners to the pattern's
  // fit that neighbour found or carries: a still tag's given corners and
  // that shift both hold from frame to frame.
  void CarryShift(const TagDetection& neighbour, TagDetection* d);
  static constexpr double kNotKnown = std::numeric_limits<double>::quiet_NaN();
  // Starts (or restarts) the track of a tag found by a coarse search.
  void Seed(const TagDetection& d, double time_s);
  // found without the tags whose plate is not wholly in view (unless
  // keep_overlapping_plates), in increasing id.
  std::vector<TagDetection> WhollyInView(std::vector<TagDetection> found, const GrayView& image);

  TagTrackerOptions options_;
  TagFamily family_;  // for the plates' patterns (plate_overlap.h)
  // tracking == false: every frame whole (libapriltag's nthreads: detector.threads).
  std::unique_ptr<AprilTagDetector> whole_frame_detector_;
  // Otherwise one single-threaded detector per worker, for strips and
  // regions: detector.threads of them, or first_search_workers if more.
  std::vector<std::unique_ptr<AprilTagDetector>> region_detectors_;
  unsigned workers_ = 1;  // of them, for the frame being tracked
  std::map<int, TrackState> tracks_;
  double largest_tag_px_ = 0.0;        // of every tag found so far: the strips' overlap
  double smallest_tag_px_ = INFINITY;  // of every tag found so far: the search's decimation
  int frame_ = 0;
  ChangedArea changes_;              // since each part of the frame was last searched
  bool search_saw_repeats_ = false;  // the last search saw an id at two places
  int full_frame_passes_ = 0, roi_passes_ = 0;
  long long searched_px_ = 0, searches_px_ = 0;  // the searches' pieces, and their frames
  long long overlapping_left_out_ = 0, found_looking_back_ = 0, remeasured_ = 0, model_fits_ = 0,
            model_shifts_carried_ = 0;
  std::map<int, TagPattern> patterns_;  // of every id tracked or fitted so far, for re-measuring and fitting
  std::deque<HeldFrame> held_;
};

}  // namespace dltsync
