// AprilTag detection through libapriltag, in dltsync's pixel convention.
//
// libapriltag puts (0,0) at the top-left corner of the top-left pixel; we put
// it at that pixel's centre (interface.md), so every coordinate it reports is
// moved by -0.5 px in u and v. The centre is libapriltag's: the image of the
// tag's centre through the fitted homography (sub-pixel). Corners in
// libapriltag's order (counter-clockwise in the image from the tag's
// bottom-left, as its documentation states); optionally both then refined
// from the black border's edges by area coverage (detect/edge_refine.h). Detection can be restricted to
// a region of interest without copying the image.
#pragma once

#include <Eigen/Core>
#include <array>
#include <future>
#include <memory>
#include <string>
#include <vector>

#include "dltsync/core/image.h"

namespace dltsync {

enum class TagCentres { kHomography, kCoverage, kModel, kModelWhereMoving };

struct AprilTagOptions {
  std::string family = "tag36h11";
  // Quads are found on an image decimated by this factor (1: full
  // resolution). Higher is faster and finds fewer small tags; the pose and
  // centre are still refined on the full image. 2 is libapriltag's default.
  // libapriltag decimates by 1.5 or by a whole number, but scales the quads
  // back by the factor given: any other factor is taken down to one of
  // those (SupportedDecimation).
  float quad_decimate = 2.0f;
  // Gaussian blur before quad finding, pixels (0: none). Helps noisy images.
  float quad_sigma = 0.0f;
  // Snap quad edges to strong gradients: more accurate corners, small cost.
  bool refine_edges = true;
  // How each tag's corners and centre are measured, for the families whose
  // black border is outermost (tag36h11, tag25h9, tag16h5); other families,
  // and tags where the chosen refinement declines, keep libapriltag's
  // homography (or, tracked, the re-measure's, tag_remeasure.h).
  //  - kHomography: no refinement (the default).
  //  - kCoverage: the area coverage of the black border's edges
  //    (detect/edge_refine.h). It wins on large sharp tags (65 px,
  //    noiseless: 0.014 against 0.13 px RMS) and loses on small compressed
  //    ones (the 27 px H.264 tags of sample_videos/giant_circles: 0.095
  //    against 0.046 px).
  //  - kModel: the whole pattern fitted to the tag's pixels
  //    (detect/tag_model_fit.h), by the tracker (which knows each id's
  //    pattern). Best on small, blurred and compressed tags (a rendered
  //    tumble's H.264 tags: median 0.014 px against kHomography's 0.044;
  //    the evaluation's activities' offsets 0.0067 against 0.0158 ms,
  //    bench/results/accuracy_tag_model.md), at 4 to 5 times run's time
  //    (bench/results/run_speed.md).
  //  - kModelWhereMoving: kModel for the tags that moved at least
  //    TagTrackerOptions::model_min_motion_px since the frame before (and
  //    those not tracked); a still tag is fitted every
  //    TagTrackerOptions::still_refit_frames frames and carries that fit's
  //    shift from its given corners in between (TagTracker::CarryShift).
  //    Its centres are within 0.002 px of kModel's at the median on a
  //    rendered tumble, from 23% of the fits, at 0.6 of its run time
  //    (bench/results/accuracy_tag_auto.md, run_speed.md). Not the
  //    default: run still exceeds twice bare decoding on fast movements.
  TagCentres centres = TagCentres::kHomography;
  double decode_sharpening = 0.25;
  // Grey levels: pixels whose neighbourhood (libapriltag's 3x3 tiles of 4x4
  // pixels, on the decimated image) spans less than this are left out of the
  // quad search, as too flat to hold a tag's edge. 5 is libapriltag's
  // default; see TagTrackerOptions::search_min_white_black_diff for more.
  int min_white_black_diff = 5;
  // Bit errors corrected per tag: more finds damaged tags, costs memory and
  // risks false detections. 2 as libapriltag's examples.
  int max_bits_corrected = 2;
  // Detections whose decision margin (a quality measure, higher is better)
  // is below this are dropped. 0 keeps all.
  double min_decision_margin = 15.0;
  // libapriltag's own thread pool (nthreads) for a detection; 1: none.
  // More is not safe with libapriltag 3.3: detectors of 2 threads crashed
  // in about 1 test run in 300, a segfault in a pool worker (the race of
  // its issue #70). The tag tracker shares its strips and regions out over
  // detectors of one thread each instead (tag_tracker.h); the first frame's
  // search on this pool, tried, had made detect of the gym-like 720p clip
  // 0.03 s faster.
  int threads = 1;

  bool IsValid(std::string* error) const;
};

// Four corners' zero vectors (Eigen's default constructor leaves them unset).
inline std::array<Eigen::Vector2d, 4> ZeroCorners() {
  return {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
}

struct TagDetection {
  int id = 0;
  Eigen::Vector2d centre_px;  // OpenCV convention
  std::array<Eigen::Vector2d, 4> corners_px;
  double decision_margin = 0.0;
  int hamming = 0;
  double size_px = 0.0;           // mean edge length of the quad
  bool coverage_refined = false;  // centre and corners from edge_refine.h
  bool remeasured = false;        // the corners given by the tracker's re-measure (tag_remeasure.h), not libapriltag
  // Frames between this detection and the pattern fit whose shift its
  // corners carry: 0 its own fit (model_fitted()), k a still tag's fit k
  // frames away (TagTrackerOptions::still_refit_frames); -1 none.
  int model_fit_age = -1;
  // Centre and corners from this detection's own fit (tag_model_fit.h).
  bool model_fitted() const { return model_fit_age == 0; }
  // Where model_fit_age >= 0, that fit's blur (TagModelFit) and its
  // corners less those given.
  Eigen::Matrix2d blur_px2 = Eigen::Matrix2d::Zero();
  std::array<Eigen::Vector2d, 4> model_shift_px = ZeroCorners();
};

// The factor libapriltag decimates by when asked for d >= 1: 1.5, or the
// whole number at or below d (1 below 1.5).
float SupportedDecimation(float d);

// Starts building the decoding table of options.family at
// options.max_bits_corrected (80-90 ms and 36.5 MB for tag36h11 at 2 bits) on a
// thread of its own, so that it is built while a video opens: a detector
// made before it is done waits for the rest instead of building it again.
// The table is kept while the future's value (or any detector) holds it;
// the future's destructor waits for the build.
std::future<std::shared_ptr<const void>> BuildFamilyTableAhead(const AprilTagOptions& options);

class AprilTagDetector {
 public:
  explicit AprilTagDetector(const AprilTagOptions& options);
  ~AprilTagDetector();
  AprilTagDetector(const AprilTagDetector&) = delete;
  AprilTagDetector& operator=(const AprilTagDetector&) = delete;

  bool ok() const;  // false if the family is unknown
  // Detections in the whole image, or in the region [u0, u0 + w) x [v0, v0 + h)
  // (clamped to the image) at the decimation and min_white_black_diff given
  // there; coordinates are always full-image.
  std::vector<TagDetection> Detect(const GrayView& image) const;
  std::vector<TagDetection> DetectInRegion(const GrayView& image, int u0, int v0, int w, int h, float quad_decimate,
                                           int min_white_black_diff) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dltsync
