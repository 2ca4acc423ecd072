// Tags whose plate is not wholly in view (detect/plate_overlap.h): the
// overlap of two plates, the image's edge, and the tracker leaving such
// tags out of their frame unless asked to keep them.
#include "dltsync/detect/plate_overlap.h"

#include <gtest/gtest.h>

#include "dltsync/core/image.h"
#include "dltsync/detect/tag_tracker.h"
#include "dltsync/markers/tag_family.h"
#include "drawn_tag.h"

namespace dltsync {
namespace {

constexpr double kPlateScale = 10.0 / 8.0;  // tag36h11

const TagFamily& Family() {
  static const TagFamily family("tag36h11");
  return family;
}

// An image without contrast: no plate shows its pattern there, so which
// one is in front cannot be told.
GrayImage Grey() { return GrayImage(640, 360, 128); }

// An axis-aligned detection whose black square spans [u0, u0 + side) x
// [v0, v0 + side) in pixel edges (centres at -0.5 from them).
TagDetection Square(int id, double u0, double v0, double side) {
  TagDetection d;
  d.id = id;
  const double a = u0 - 0.5, b = v0 - 0.5;
  // libapriltag's order: (-1, 1), (1, 1), (1, -1), (-1, -1), y down.
  d.corners_px = {Eigen::Vector2d(a, b + side), Eigen::Vector2d(a + side, b + side), Eigen::Vector2d(a + side, b),
                  Eigen::Vector2d(a, b)};
  d.centre_px = Eigen::Vector2d(a + side / 2, b + side / 2);
  d.size_px = side;
  return d;
}

TEST(PlateOverlap, ThePlateIsTheBlackSquareWithItsWhiteBorder) {
  const auto plate = PlateCorners(Square(0, 100, 100, 40), kPlateScale);
  Eigen::Vector2d lo = plate[0], hi = plate[0];
  for (const Eigen::Vector2d& c : plate) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
  EXPECT_NEAR(lo.x(), 99.5 - 5, 1e-3);
  EXPECT_NEAR(hi.x(), 139.5 + 5, 1e-3);
  EXPECT_NEAR(lo.y(), 99.5 - 5, 1e-3);
  EXPECT_NEAR(hi.y(), 139.5 + 5, 1e-3);
}

TEST(PlateOverlap, PlatesThatOverlapAreFlaggedAndOnesThatTouchAreNot) {
  // Plates 50 px across (5 px of white border); a gap, contact, 0.3 px and
  // 3 px of overlap.
  for (const auto& [gap_px, flagged] :
       std::vector<std::pair<double, bool>>{{4.0, false}, {0.0, false}, {-0.3, false}, {-3.0, true}}) {
    const std::vector<TagDetection> tags = {Square(1, 100, 100, 40), Square(2, 150 + gap_px, 100, 40)};
    const std::vector<bool> flags = PlatesNotWhollyInView(tags, Family(), Grey().view());
    EXPECT_EQ(flags[0], flagged) << "gap " << gap_px;
    EXPECT_EQ(flags[1], flagged) << "gap " << gap_px;
  }
}

TEST(PlateOverlap, APlateThatLeavesTheImageIsFlagged) {
  // Black squares inside the image; the first one's white border is not.
  const std::vector<TagDetection> tags = {Square(1, 2, 100, 40), Square(2, 300, 100, 40)};
  const std::vector<bool> flags = PlatesNotWhollyInView(tags, Family(), Grey().view());
  EXPECT_TRUE(flags[0]);
  EXPECT_FALSE(flags[1]);
}

constexpr int kCellPx = 5;

void DrawTag(const TagFamily& family, int id, int u0, int v0, GrayImage* image) {
  testing::DrawTag(family, id, u0, v0, kCellPx, image);
}

// Tag 3's plate covers tag 2's white border and 2 px of its black one: tag
// 2's centre comes out a pixel off, and nothing in the detection shows it.
// By default both are left out (which is in front cannot be told); kept on
// request.
TEST(PlateOverlap, TheTrackerLeavesOutATagHalfBehindAnotherPlate) {
  const TagFamily family("tag36h11");
  ASSERT_TRUE(family.ok());
  GrayImage image(400, 240, 128);
  DrawTag(family, 2, 100, 100, &image);
  DrawTag(family, 3, 143, 100, &image);  // tag 2's plate ends at 150, its black at 145
  DrawTag(family, 5, 260, 100, &image);  // apart from both
  const Eigen::Vector2d true_centre_of_2(100 + 25 - 0.5, 100 + 25 - 0.5);
  for (const bool keep : {false, true}) {
    TagTrackerOptions options;
    options.keep_overlapping_plates = keep;
    TagTracker tracker(options);
    EXPECT_TRUE(tracker.Process(image.view(), 0.0).empty()) << "held for looking back";
    const std::vector<TrackedFrame> frames = tracker.Finish();
    ASSERT_EQ(frames.size(), 1u);
    const std::vector<TagDetection>& found = frames[0].detections;
    if (!keep) {
      ASSERT_EQ(found.size(), 1u);
      EXPECT_EQ(found[0].id, 5);
      EXPECT_EQ(tracker.overlapping_left_out(), 2);
      continue;
    }
    ASSERT_EQ(found.size(), 3u);
    EXPECT_EQ(found[0].id, 2);
    EXPECT_GT((found[0].centre_px - true_centre_of_2).norm(), 0.5) << "the cut edge moves the centre";
    EXPECT_GT(found[0].decision_margin, 50.0) << "and the decoding does not show it";
    EXPECT_EQ(tracker.overlapping_left_out(), 0);
  }
}

// A small plate in front of a large one, its white border over 1 px of the
// large one's black: the large one's plate, grown from its cut quad, reaches
// into the small one's black, where the image shows the small one's
// pattern and not the large one's white border. The small one is kept.
TEST(PlateOverlap, ThePlateInFrontIsKeptWhereTheImageShowsIt) {
  GrayImage image(400, 240, 128);
  testing::DrawTag(Family(), 2, 100, 100, 6, &image);  // black square [106, 154)
  testing::DrawTag(Family(), 3, 153, 100, 3, &image);  // in front: its white border over column 153
  TagTracker tracker(TagTrackerOptions{});
  tracker.Process(image.view(), 0.0);
  const std::vector<TrackedFrame> frames = tracker.Finish();
  ASSERT_EQ(frames.size(), 1u);
  ASSERT_EQ(frames[0].detections.size(), 1u) << "the one behind is left out";
  EXPECT_EQ(frames[0].detections[0].id, 3);
  EXPECT_EQ(tracker.overlapping_left_out(), 1);
}

}  // namespace
}  // namespace dltsync
