#include "dltsync/detect/apriltag_detector.h"

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/common/image_u8.h>
#include <apriltag/common/zarray.h>
}

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <utility>

#include "dltsync/detect/edge_refine.h"
#include "dltsync/markers/tag_family.h"

namespace dltsync {

bool AprilTagOptions::IsValid(std::string* error) const {
  if (!(quad_decimate >= 1.0f)) {
    *error = "quad_decimate must be >= 1";
    return false;
  }
  if (quad_sigma < 0 || threads < 1 || max_bits_corrected < 0 || max_bits_corrected > 3 || min_white_black_diff < 0 ||
      min_white_black_diff > 255) {
    *error = "quad_sigma >= 0, threads >= 1, max_bits_corrected in 0..3, min_white_black_diff in 0..255";
    return false;
  }
  if (!TagFamily(family).ok()) {
    *error = "unknown tag family '" + family + "'";
    return false;
  }
  return true;
}

float SupportedDecimation(float d) {
  if (d < 1.5f) return 1.0f;
  if (d < 2.0f) return 1.5f;
  return std::floor(d);
}

namespace {

// A family with its decoding table (libapriltag's quick-decode hash of every
// code within max_bits_corrected bits: 36.5 MB of heap for tag36h11 at 2 bits,
// and about half of a one-photo detect's run time to build), built once and
// shared by every detector of the process that uses the family at that
// correction: the table is read only while decoding, so detectors on other
// threads may share it. libapriltag frees a family's table when a detector
// it was added to is destroyed; so the table belongs to a keeper detector of
// its own, destroyed with the last user, and each user's detector forgets
// the family before it is destroyed.
class SharedFamily {
 public:
  SharedFamily(const std::string& name, int bits) : family_(name) {
    if (!family_.ok()) return;
    keeper_ = apriltag_detector_create();
    apriltag_detector_add_family_bits(keeper_, family_.get(), bits);  // builds the table
  }
  ~SharedFamily() {
    if (keeper_) apriltag_detector_destroy(keeper_);  // frees the table, before the family goes
  }
  const TagFamily& family() const { return family_; }

 private:
  TagFamily family_;
  apriltag_detector_t* keeper_ = nullptr;
};

std::shared_ptr<const SharedFamily> FamilyTable(const std::string& name, int bits) {
  static std::mutex mutex;
  static std::map<std::pair<std::string, int>, std::weak_ptr<const SharedFamily>> tables;
  const std::lock_guard<std::mutex> lock(mutex);
  std::weak_ptr<const SharedFamily>& entry = tables[{name, bits}];
  std::shared_ptr<const SharedFamily> table = entry.lock();
  if (!table) entry = table = std::make_shared<const SharedFamily>(name, bits);
  return table;
}

}  // namespace

std::future<std::shared_ptr<const void>> BuildFamilyTableAhead(const AprilTagOptions& options) {
  return std::async(std::launch::async, [family = options.family, bits = options.max_bits_corrected] {
    return std::shared_ptr<const void>(FamilyTable(family, bits));
  });
}

struct AprilTagDetector::Impl {
  AprilTagOptions options;
  std::shared_ptr<const SharedFamily> table;
  apriltag_detector_t* td = nullptr;
  int border_cells = 0;  // cells across the black border when it is outermost and refined; else 0
  ~Impl() {
    if (!td) return;
    zarray_clear(td->tag_families);  // so that destroying td leaves the shared table alone
    apriltag_detector_destroy(td);
  }
};

AprilTagDetector::AprilTagDetector(const AprilTagOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->table = FamilyTable(options.family, options.max_bits_corrected);
  if (!impl_->table->family().ok()) return;
  impl_->td = apriltag_detector_create();
  // The table is built: adding the family only registers it.
  apriltag_detector_add_family_bits(impl_->td, impl_->table->family().get(), options.max_bits_corrected);
  impl_->td->quad_decimate = options.quad_decimate;
  impl_->td->quad_sigma = options.quad_sigma;
  impl_->td->refine_edges = options.refine_edges;
  impl_->td->decode_sharpening = options.decode_sharpening;
  impl_->td->nthreads = options.threads;
  const apriltag_family_t* f = impl_->table->family().get();
  if (options.centres == TagCentres::kCoverage && !f->reversed_border && f->total_width == f->width_at_border + 2)
    impl_->border_cells = f->width_at_border;
}

AprilTagDetector::~AprilTagDetector() = default;
bool AprilTagDetector::ok() const { return impl_->td != nullptr; }

std::vector<TagDetection> AprilTagDetector::Detect(const GrayView& image) const {
  return DetectInRegion(image, 0, 0, image.width, image.height, impl_->options.quad_decimate,
                        impl_->options.min_white_black_diff);
}

std::vector<TagDetection> AprilTagDetector::DetectInRegion(const GrayView& image, int u0, int v0, int w, int h,
                                                           float quad_decimate, int min_white_black_diff) const {
  std::vector<TagDetection> out;
  if (!ok()) return out;
  const int x0 = std::clamp(u0, 0, image.width), y0 = std::clamp(v0, 0, image.height);
  const int x1 = std::clamp(u0 + w, 0, image.width), y1 = std::clamp(v0 + h, 0, image.height);
  if (x1 - x0 < 8 || y1 - y0 < 8) return out;
  // A view into the caller's buffer: libapriltag only reads it.
  image_u8_t view = {x1 - x0, y1 - y0, image.stride_bytes,
                     const_cast<uint8_t*>(image.data + static_cast<long>(y0) * image.stride_bytes + x0)};
  impl_->td->quad_decimate = SupportedDecimation(quad_decimate);
  impl_->td->qtp.min_white_black_diff = min_white_black_diff;
  zarray_t* detections = apriltag_detector_detect(impl_->td, &view);
  for (int i = 0; i < zarray_size(detections); ++i) {
    apriltag_detection_t* d;
    zarray_get(detections, i, &d);
    if (d->decision_margin < impl_->options.min_decision_margin) continue;
    TagDetection t;
    t.id = d->id;
    t.hamming = d->hamming;
    t.decision_margin = d->decision_margin;
    // libapriltag's pixel corner convention to pixel centres: -0.5 px.
    t.centre_px = Eigen::Vector2d(d->c[0] + x0 - 0.5, d->c[1] + y0 - 0.5);
    double perimeter = 0.0;
    for (int k = 0; k < 4; ++k) {
      t.corners_px[k] = Eigen::Vector2d(d->p[k][0] + x0 - 0.5, d->p[k][1] + y0 - 0.5);
      perimeter += std::hypot(d->p[k][0] - d->p[(k + 1) % 4][0], d->p[k][1] - d->p[(k + 1) % 4][1]);
    }
    t.size_px = perimeter / 4;
    SquareRefinement refined;
    if (impl_->border_cells > 0 &&
        RefineSquareByEdgeCoverage(image, t.corners_px, impl_->border_cells, EdgeRefineOptions{}, &refined)) {
      t.corners_px = refined.corners_px;
      t.centre_px = refined.centre_px;
      t.coverage_refined = true;
    }
    out.push_back(t);
  }
  apriltag_detections_destroy(detections);
  return out;
}

}  // namespace dltsync
