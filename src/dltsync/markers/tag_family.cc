#include "dltsync/markers/tag_family.h"

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/common/image_u8.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
}

namespace dltsync {
namespace {
struct Entry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};
const Entry kFamilies[] = {
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tag36h10", tag36h10_create, tag36h10_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
    {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
    {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
    {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
    {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
};
}  // namespace

TagFamily::TagFamily(const std::string& name) : name_(name) {
  for (const Entry& e : kFamilies)
    if (name == e.name) {
      family_ = e.create();
      destroy_ = e.destroy;
    }
}

TagFamily::~TagFamily() {
  if (family_) destroy_(family_);
}

int TagFamily::num_codes() const { return family_ ? static_cast<int>(family_->ncodes) : 0; }

double TagFamily::plate_scale() const { return static_cast<double>(family_->total_width) / family_->width_at_border; }

std::vector<unsigned char> TagFamily::Pattern(int id, int* total_width, int* width_at_border) const {
  image_u8_t* im = apriltag_to_image(family_, id);
  std::vector<unsigned char> cells(static_cast<size_t>(im->width) * im->height);
  for (int y = 0; y < im->height; ++y)
    for (int x = 0; x < im->width; ++x) cells[y * im->width + x] = im->buf[y * im->stride + x];
  *total_width = im->width;
  *width_at_border = family_->width_at_border;
  image_u8_destroy(im);
  return cells;
}

std::vector<std::string> TagFamily::Names() {
  std::vector<std::string> names;
  for (const Entry& e : kFamilies) names.emplace_back(e.name);
  return names;
}

}  // namespace dltsync
