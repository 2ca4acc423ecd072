// The tag tracker on frames drawn from tag36h11's own patterns: every tag in
// every frame, at the centre it was drawn at, found by region passes once
// tracked and by a whole-frame pass every full_frame_interval frames.
#include "dltsync/detect/tag_tracker.h"

#include <gtest/gtest.h>

#include "dltsync/core/image.h"
#include "dltsync/markers/tag_family.h"

namespace dltsync {
namespace {

constexpr int kCellPx = 5;

// Draws tag id with its top-left corner at (u0, v0), kCellPx a cell.
void DrawTag(const TagFamily& family, int id, int u0, int v0, GrayImage* image) {
  int total = 0, at_border = 0;
  const std::vector<unsigned char> cells = family.Pattern(id, &total, &at_border);
  for (int r = 0; r < total * kCellPx; ++r)
    for (int c = 0; c < total * kCellPx; ++c)
      image->pixels[static_cast<size_t>(v0 + r) * image->width + u0 + c] =
          cells[static_cast<size_t>(r / kCellPx) * total + c / kCellPx];
}

TEST(TagTracker, FollowsMovingTagsToTheirDrawnCentres) {
  const TagFamily family("tag36h11");
  ASSERT_TRUE(family.ok());
  int total = 0, at_border = 0;
  family.Pattern(0, &total, &at_border);
  const double size_px = total * kCellPx;
  TagTrackerOptions options;
  TagTracker tracker(options);
  ASSERT_TRUE(tracker.ok());
  constexpr int kFrames = 30;
  for (int f = 0; f < kFrames; ++f) {
    GrayImage image(640, 360, 128);
    const int u3 = 40 + 3 * f, v3 = 60 + f, u7 = 400 - 2 * f, v7 = 200;
    DrawTag(family, 3, u3, v3, &image);
    DrawTag(family, 7, u7, v7, &image);
    const std::vector<TagDetection> found = tracker.Process(image.view(), f / 50.0);
    ASSERT_EQ(found.size(), 2u) << "frame " << f;
    EXPECT_EQ(found[0].id, 3);
    EXPECT_EQ(found[1].id, 7);
    // The centre of the drawn square, in OpenCV's convention (pixel centres).
    const Eigen::Vector2d want3(u3 + size_px / 2 - 0.5, v3 + size_px / 2 - 0.5);
    const Eigen::Vector2d want7(u7 + size_px / 2 - 0.5, v7 + size_px / 2 - 0.5);
    EXPECT_LT((found[0].centre_px - want3).norm(), 0.25) << "frame " << f;
    EXPECT_LT((found[1].centre_px - want7).norm(), 0.25) << "frame " << f;
    EXPECT_EQ(found[0].hamming, 0);
  }
  // Frames 0, 10 and 20 are searched whole; the rest by regions only.
  EXPECT_EQ(tracker.full_frame_passes(), 3);
  EXPECT_GE(tracker.roi_passes(), 2 * (kFrames - 3));
}

TEST(TagTracker, ALostTagIsFoundAgainWhereItWas) {
  const TagFamily family("tag36h11");
  TagTracker tracker(TagTrackerOptions{});
  for (int f = 0; f < 20; ++f) {
    GrayImage image(320, 240, 128);
    const bool hidden = f >= 5 && f < 8;  // a limb passes in front of it
    if (!hidden) DrawTag(family, 11, 100, 80, &image);
    const auto found = tracker.Process(image.view(), f / 50.0);
    EXPECT_EQ(found.size(), hidden ? 0u : 1u) << "frame " << f;
  }
  EXPECT_EQ(tracker.full_frame_passes(), 2) << "found again by its region, not by waiting for a whole-frame pass";
}

}  // namespace
}  // namespace dltsync
