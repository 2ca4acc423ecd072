// Tags whose plate is not wholly in view, so that part of their edge may be
// hidden.
//
// A tag is printed on a plate: its black-bordered square and a white border
// around it (tag36h11: 8 cells across the black border, 10 with the white
// one; libapriltag's width_at_border and total_width). libapriltag fits the
// black square's edges. Where something covers the white border and part of
// the black one (another plate in front: a 3D calibration object seen
// obliquely, two hands side by side on a bar), or the image ends there, the
// edge it fits is the occluder's and the centre moves by up to half the
// covered width; for a static tag, by the same amount in every frame, so
// that no median over frames removes it. The decoded bits and the decision
// margin do not show it: on the giant-circles sample, cam2's tag14 sits
// 0.53 px off its true centre in every frame with a margin of 160.
//
// The plate in the image: the tag's plane mapped by the homography of its
// four corners, (+-1, +-1) to the black square's corners and (+-s, +-s) to
// the plate's, s = total_width / width_at_border. Two plates overlap when
// their intersection is wider than 0.5 px (its area over half its
// perimeter: a strip's width). Plates that only touch do not count: two
// faces of a tag cube in the AprilTag project's photos meet in a strip
// 0.35 px wide by that measure, where cam2's tag14, half behind tag5 in the
// giant-circles sample, is covered by a strip 2.3 px wide. Which of the two
// is in front is told by the image: over the overlap, the plate in front
// shows its own pattern (its cells' black and white, predicted through its
// homography, within kFrontMismatch of its contrast on average) and the
// other does not. Where both show theirs (white border on white border)
// or neither does, it cannot be told, and both are flagged; so is a plate
// that reaches past the image's edge.
#pragma once

#include <vector>

#include "dltsync/detect/apriltag_detector.h"
#include "dltsync/markers/tag_family.h"

namespace dltsync {

// The plate's corners (image px, in the order of the tag's corners) for a
// plate s times the black square's size.
std::array<Eigen::Vector2d, 4> PlateCorners(const TagDetection& tag, double plate_scale);

// flags[i]: detections[i]'s plate is behind another detection's (or may
// be), or leaves the image; detections of `family` in image.
std::vector<bool> PlatesNotWhollyInView(const std::vector<TagDetection>& detections, const TagFamily& family,
                                        const GrayView& image);

}  // namespace dltsync
