// Re-measuring a known tag at a predicted place (detect/tag_remeasure.h):
// tags drawn from tag36h11's patterns at 8x and area-averaged down (so their
// edges lie at exact sub-pixel places), then blurred as optics and codecs do.
// The re-measured centre must lie on the drawn one from predictions a few
// pixels off; a wrong id, a prediction too far off or a half-covered tag
// must be refused, not measured.
#include "dltsync/detect/tag_remeasure.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "dltsync/markers/tag_family.h"
#include "drawn_tag.h"

namespace dltsync {
namespace {

constexpr int kScale = 8;

// A 320 x 240 grey image with tag `id`, cell_px a cell, its whole pattern's
// top-left pixel edge at (u0, v0) (fractions of 1/8 px), blurred by sigma px.
struct DrawnTag {
  GrayImage image;
  std::array<Eigen::Vector2d, 4> corners;  // of the black square, libapriltag's order
  Eigen::Vector2d centre;
};

DrawnTag Draw(const TagFamily& family, int id, double u0, double v0, int cell_px, double blur_sigma_px) {
  GrayImage big(320 * kScale, 240 * kScale, 140);
  testing::DrawTag(family, id, static_cast<int>(std::lround(u0 * kScale)), static_cast<int>(std::lround(v0 * kScale)),
                   cell_px * kScale, &big);
  cv::Mat small;
  cv::resize(cv::Mat(big.height, big.width, CV_8U, big.pixels.data()), small, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
  if (blur_sigma_px > 0) cv::GaussianBlur(small, small, cv::Size(0, 0), blur_sigma_px);
  DrawnTag d;
  d.image = GrayImage(320, 240);
  std::copy(small.datastart, small.dataend, d.image.pixels.begin());
  // Pixel edges to pixel centres: -0.5.
  const double lo_u = u0 + cell_px - 0.5, hi_u = u0 + 9 * cell_px - 0.5;
  const double lo_v = v0 + cell_px - 0.5, hi_v = v0 + 9 * cell_px - 0.5;
  d.corners = {Eigen::Vector2d(lo_u, hi_v), Eigen::Vector2d(hi_u, hi_v), Eigen::Vector2d(hi_u, lo_v),
               Eigen::Vector2d(lo_u, lo_v)};
  d.centre = Eigen::Vector2d(0.5 * (lo_u + hi_u), 0.5 * (lo_v + hi_v));
  return d;
}

std::array<Eigen::Vector2d, 4> Moved(std::array<Eigen::Vector2d, 4> corners, const Eigen::Vector2d& by) {
  for (Eigen::Vector2d& c : corners) c += by;
  return corners;
}

// Sharp or lightly blurred, the crossings' centroids put the edges where
// they were drawn, wherever they fall between pixels. Blurred by 0.8 px on
// 4 px cells, the border's neighbours (the data bits, a cell in) reach into
// the window and move the centre by up to about 0.04 px; libapriltag's own
// fit on the same images is 0.026-0.155 px off (measured while writing this).
TEST(TagRemeasure, FindsADrawnTagsCentreFromAPredictionAFewPixelsOff) {
  const TagFamily family("tag36h11");
  ASSERT_TRUE(family.ok());
  RemeasureOptions options;
  options.search_px = 2.5;
  int measured = 0;
  for (const double blur : {0.0, 0.5, 0.8}) {
    const double tolerance_px = blur < 0.6 ? 0.02 : 0.06;
    for (const double du : {0.0, 0.375, 0.625}) {
      const DrawnTag tag = Draw(family, 5, 100 + du, 80.125, 4, blur);
      for (const Eigen::Vector2d& off : {Eigen::Vector2d(0, 0), Eigen::Vector2d(1.6, -1.1), Eigen::Vector2d(-2, 1.5)}) {
        TagDetection d;
        ASSERT_TRUE(RemeasureTag(tag.image.view(), Moved(tag.corners, off), PatternOf(family, 5), options, &d))
            << "blur " << blur << " du " << du << " off " << off.transpose();
        EXPECT_EQ(d.id, 5);
        EXPECT_EQ(d.hamming, 0);
        EXPECT_GT(d.decision_margin, 30.0);
        EXPECT_LT((d.centre_px - tag.centre).norm(), tolerance_px) << "blur " << blur << " du " << du;
        for (int k = 0; k < 4; ++k) EXPECT_LT((d.corners_px[k] - tag.corners[k]).norm(), 2 * tolerance_px);
        EXPECT_NEAR(d.size_px, 32.0, 0.1);
        ++measured;
      }
    }
  }
  EXPECT_EQ(measured, 27);
}

TEST(TagRemeasure, RefusesAnotherIdAFarPredictionAndAHalfCoveredTag) {
  const TagFamily family("tag36h11");
  const DrawnTag tag = Draw(family, 5, 100, 80, 4, 0.8);
  RemeasureOptions options;
  options.search_px = 2.5;
  TagDetection d;
  ASSERT_TRUE(RemeasureTag(tag.image.view(), tag.corners, PatternOf(family, 5), options, &d));
  EXPECT_FALSE(RemeasureTag(tag.image.view(), tag.corners, PatternOf(family, 6), options, &d)) << "another id";
  EXPECT_FALSE(RemeasureTag(tag.image.view(), Moved(tag.corners, {4.5, 0}), PatternOf(family, 5), options, &d))
      << "a prediction more than a cell off";
  GrayImage covered = tag.image;
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 122; ++u) covered.pixels[static_cast<size_t>(v) * 320 + u] = 90;  // a limb over its left half
  EXPECT_FALSE(RemeasureTag(covered.view(), tag.corners, PatternOf(family, 5), options, &d)) << "half covered";
  // Rotated by a quarter turn, the corners no longer name the same corners
  // of the pattern: the bits are another code.
  const std::array<Eigen::Vector2d, 4> turned = {tag.corners[1], tag.corners[2], tag.corners[3], tag.corners[0]};
  EXPECT_FALSE(RemeasureTag(tag.image.view(), turned, PatternOf(family, 5), options, &d)) << "a quarter turn";
}

TEST(TagRemeasure, LeavesFamiliesWhoseBlackBorderIsNotOutermostToTheSearch) {
  const TagFamily family("tagStandard41h12");
  ASSERT_TRUE(family.ok());
  const TagPattern pattern = PatternOf(family, 0);
  EXPECT_FALSE(pattern.black_border_outermost);
  EXPECT_TRUE(PatternOf(TagFamily("tag36h11"), 0).black_border_outermost);
  GrayImage image(320, 240, 140);
  TagDetection d;
  EXPECT_FALSE(
      RemeasureTag(image.view(),
                   {Eigen::Vector2d(10, 50), Eigen::Vector2d(50, 50), Eigen::Vector2d(50, 10), Eigen::Vector2d(10, 10)},
                   pattern, {}, &d));
}

}  // namespace
}  // namespace dltsync
