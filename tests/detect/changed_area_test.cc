// What the tracker's searches for new tags cover: the blocks that changed
// since each was last searched, not a change of the whole image's lighting.
#include "dltsync/detect/changed_area.h"

#include <gtest/gtest.h>

#include <random>

#include "dltsync/core/image.h"

namespace dltsync {
namespace {

// A cluttered wall: random grey rectangles on mid-grey.
GrayImage Clutter(int width, int height) {
  GrayImage image(width, height, 120);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> u(0, width - 1), v(0, height - 1), size(8, 60), grey(30, 220);
  for (int k = 0; k < 40; ++k) {
    const int u0 = u(rng), v0 = v(rng), w = size(rng), h = size(rng);
    const auto g = static_cast<std::uint8_t>(grey(rng));
    for (int r = v0; r < std::min(height, v0 + h); ++r)
      for (int c = u0; c < std::min(width, u0 + w); ++c) image.pixels[static_cast<size_t>(r) * width + c] = g;
  }
  return image;
}

// Every pixel x gain + shift, with noise of sigma grey levels, rounded.
GrayImage Relit(const GrayImage& image, double gain, double shift, double sigma, unsigned seed) {
  GrayImage out = image;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  for (std::uint8_t& p : out.pixels)
    p = static_cast<std::uint8_t>(std::clamp(gain * p + shift + noise(rng), 0.0, 255.0));
  return out;
}

// A black and white checkerboard square (a tag's contrast) at (u0, v0).
void DrawChecks(int u0, int v0, int size, GrayImage* image) {
  for (int r = v0; r < v0 + size; ++r)
    for (int c = u0; c < u0 + size; ++c)
      image->pixels[static_cast<size_t>(r) * image->width + c] = ((r - v0) / 4 + (c - u0) / 4) % 2 ? 255 : 0;
}

TEST(ChangedArea, WhatWasNeverSearchedHasChanged) {
  ChangedArea changes(4.0);
  const GrayImage wall = Clutter(640, 360);
  changes.Look(wall.view());
  const std::vector<PixelBox> all = changes.Changed(20);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].area(), 640L * 360);
  // Only the left half searched: the same frame again has the right half left.
  changes.MarkSearched({0, 0, 320, 360});
  changes.Look(wall.view());
  const std::vector<PixelBox> right = changes.Changed(0);
  ASSERT_EQ(right.size(), 1u);
  EXPECT_EQ(right[0].u0, 320 - ChangedArea::kBlockPx) << "joined with the blocks a block away";
  EXPECT_EQ(right[0].u1, 640);
  changes.MarkSearched(right[0]);
  changes.Look(wall.view());
  EXPECT_TRUE(changes.Changed(20).empty());
}

TEST(ChangedArea, WhatWasForgottenIsSearchedAgainUnchanged) {
  ChangedArea changes(4.0);
  const GrayImage wall = Clutter(640, 360);
  changes.Look(wall.view());
  changes.MarkSearched({0, 0, 640, 360});
  changes.Forget({101, 51, 130, 70});  // blocks 12-16 across, 6-8 down
  changes.Look(wall.view());
  const std::vector<PixelBox> boxes = changes.Changed(0);
  ASSERT_EQ(boxes.size(), 1u);
  const PixelBox& b = boxes[0];
  // The blocks it touches, joined with those a block away.
  EXPECT_EQ(b.u0, 11 * ChangedArea::kBlockPx);
  EXPECT_EQ(b.v0, 5 * ChangedArea::kBlockPx);
  EXPECT_EQ(b.u1, 18 * ChangedArea::kBlockPx);
  EXPECT_EQ(b.v1, 10 * ChangedArea::kBlockPx);
}

TEST(ChangedArea, ANewTagIsBoxedWhereTheLightingAndTheNoiseAreNot) {
  ChangedArea changes(4.0);
  const GrayImage wall = Clutter(640, 360);
  changes.Look(Relit(wall, 1.0, 0.0, 2.0, 1).view());
  changes.MarkSearched({0, 0, 640, 360});
  // 6% brighter and 3 grey levels up, fresh noise, and a tag-like square.
  GrayImage now = Relit(wall, 1.06, 3.0, 2.0, 2);
  changes.Look(now.view());
  EXPECT_TRUE(changes.Changed(20).empty()) << "the lighting and the noise move no tag";
  DrawChecks(301, 149, 24, &now);
  changes.Look(now.view());
  const std::vector<PixelBox> boxes = changes.Changed(20);
  ASSERT_EQ(boxes.size(), 1u);
  const PixelBox& b = boxes[0];
  // The square's blocks, grown by 20 px (and the block it reaches into).
  EXPECT_LE(b.u0, 301 - 20);
  EXPECT_LE(b.v0, 149 - 20);
  EXPECT_GE(b.u1, 325 + 20);
  EXPECT_GE(b.v1, 173 + 20);
  EXPECT_LT(b.area(), 100L * 100) << "not much more than the square and its growth";
}

}  // namespace
}  // namespace dltsync
