// AprilTag families of libapriltag by name (tag36h11, tag25h9, tag16h5,
// tagStandard41h12, ...), owned: created on construction, destroyed with the
// object. "May be empty, never NULL": get() is null only when !ok().
#pragma once

#include <string>
#include <vector>

struct apriltag_family;

namespace dltsync {

class TagFamily {
 public:
  explicit TagFamily(const std::string& name);
  ~TagFamily();
  TagFamily(const TagFamily&) = delete;
  TagFamily& operator=(const TagFamily&) = delete;

  bool ok() const { return family_ != nullptr; }
  apriltag_family* get() const { return family_; }
  const std::string& name() const { return name_; }
  int num_codes() const;
  // The printed tag's size over its black-bordered square's: total_width /
  // width_at_border (tag36h11: 10 / 8, the white border one cell wide).
  double plate_scale() const;
  // The tag's pattern, total_width x total_width cells, row-major, 0 black
  // and 255 white (libapriltag's apriltag_to_image); the black-bordered part
  // spans the middle width_at_border cells.
  std::vector<unsigned char> Pattern(int id, int* total_width, int* width_at_border) const;

  static std::vector<std::string> Names();

 private:
  std::string name_;
  apriltag_family* family_ = nullptr;
  void (*destroy_)(apriltag_family*) = nullptr;
};

}  // namespace dltsync
