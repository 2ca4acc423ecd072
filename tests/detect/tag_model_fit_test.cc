// The whole-pattern fit of a tag's corners (detect/tag_model_fit.h) on tags
// drawn exactly: each pixel the mean of 16 x 16 jittered samples of the
// pattern seen through a homography (so edges at every angle lie where they
// were drawn, to about 0.004 px), on a textured background, then blurred as
// optics do. Small and foreshortened tags, whose edges the re-measure's
// crossings cannot separate from their neighbours', are the case it is for.
#include "dltsync/detect/tag_model_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "dltsync/detect/tag_homography.h"
#include "dltsync/markers/tag_family.h"

namespace dltsync {
namespace {

constexpr int kWidth = 160, kHeight = 120;

// The black square's corners (libapriltag's order): side_px across, squashed
// to `squash` along its y, turned by angle_deg, with a perspective tilt
// moving its corners 0 to `tilt_px` further.
std::array<Eigen::Vector2d, 4> Corners(const Eigen::Vector2d& centre, double side_px, double squash, double angle_deg,
                                       double tilt_px) {
  const double a = angle_deg * M_PI / 180;
  const Eigen::Vector2d ex = 0.5 * side_px * Eigen::Vector2d(std::cos(a), std::sin(a));
  const Eigen::Vector2d ey = 0.5 * side_px * squash * Eigen::Vector2d(-std::sin(a), std::cos(a));
  return {centre - ex + ey * (1 + tilt_px / side_px), centre + ex + ey * (1 + tilt_px / side_px), centre + ex - ey,
          centre - ex - ey};
}

// The background: a smooth texture of mid greys, unlike the tag's margin.
double Background(double u, double v) { return 110 + 40 * std::sin(0.9 * u + 0.4 * v) * std::cos(0.7 * v - 0.3 * u); }

// Drawn at 4 times the resolution (4 x 4 jittered samples a pixel there),
// blurred there (cv::GaussianBlur at 4 sigma: a kernel fine enough to be
// the continuous one), and area-averaged down.
GrayImage Draw(const TagPattern& pattern, const std::array<Eigen::Vector2d, 4>& corners, double blur_sigma_px) {
  constexpr int kScale = 4, kSamples = 4;
  const Eigen::Matrix3d to_tag = TagToImage(corners).inverse();
  const double cell = 2.0 / pattern.width_at_border, origin = -1 - cell;
  std::mt19937 random(7);
  std::uniform_real_distribution<double> jitter(0, 1);
  cv::Mat fine(kHeight * kScale, kWidth * kScale, CV_64F);
  for (int y = 0; y < fine.rows; ++y)
    for (int x = 0; x < fine.cols; ++x) {
      double sum = 0;
      for (int i = 0; i < kSamples; ++i)
        for (int j = 0; j < kSamples; ++j) {
          // Pixel centres at whole numbers: the fine pixel's corner is at
          // (x / kScale - 0.5, y / kScale - 0.5).
          const double su = (x + (j + jitter(random)) / kSamples) / kScale - 0.5,
                       sv = (y + (i + jitter(random)) / kSamples) / kScale - 0.5;
          const Eigen::Vector2d q = MapPoint(to_tag, su, sv);
          const int c = static_cast<int>(std::floor((q.x() - origin) / cell)),
                    r = static_cast<int>(std::floor((q.y() - origin) / cell));
          if (c < 0 || r < 0 || c >= pattern.total_width || r >= pattern.total_width)
            sum += Background(su, sv);
          else
            sum += pattern.cells[static_cast<size_t>(r) * pattern.total_width + c] >= 128 ? 230 : 25;
        }
      fine.at<double>(y, x) = sum / (kSamples * kSamples);
    }
  if (blur_sigma_px > 0) cv::GaussianBlur(fine, fine, cv::Size(0, 0), kScale * blur_sigma_px);
  cv::Mat image;
  cv::resize(fine, image, cv::Size(kWidth, kHeight), 0, 0, cv::INTER_AREA);
  GrayImage out(kWidth, kHeight);
  for (int v = 0; v < kHeight; ++v)
    for (int u = 0; u < kWidth; ++u)
      out.pixels[static_cast<size_t>(v) * kWidth + u] =
          static_cast<unsigned char>(std::clamp(std::lround(image.at<double>(v, u)), 0L, 255L));
  return out;
}

std::array<Eigen::Vector2d, 4> Moved(std::array<Eigen::Vector2d, 4> corners, double by_px) {
  const Eigen::Vector2d offsets[4] = {
      {by_px, -0.5 * by_px}, {-0.7 * by_px, by_px}, {0.4 * by_px, 0.8 * by_px}, {-by_px, -0.3 * by_px}};
  for (int k = 0; k < 4; ++k) corners[k] += offsets[k];
  return corners;
}

// 16 and 24 px black squares (2 and 3 px cells), square-on or squashed to
// 0.6, at three angles, sharp or blurred by 0.7 px, from corners 0.3 px
// off. The fit's centre is within 0.03 px everywhere (0.0001-0.022 px
// when this was written); the re-measure's crossings on the same images
// are 0.005-0.39 px off (or refused) once blurred, where its window takes in
// the neighbouring cells' edges.
TEST(TagModelFit, FindsSmallForeshortenedTagsCentres) {
  const TagFamily family("tag36h11");
  ASSERT_TRUE(family.ok());
  const TagPattern pattern = PatternOf(family, 5);
  double fit_sum = 0, remeasure_sum = 0;
  int blurred = 0, remeasured = 0;
  for (const double side : {16.0, 24.0})
    for (const double squash : {1.0, 0.6})
      for (const double angle : {0.0, 17.0, 38.0})
        for (const double blur : {0.0, 0.7}) {
          SCOPED_TRACE(::testing::Message()
                       << "side " << side << " squash " << squash << " angle " << angle << " blur " << blur);
          const std::array<Eigen::Vector2d, 4> truth = Corners({80.3, 60.6}, side, squash, angle, 1.5);
          const GrayImage image = Draw(pattern, truth, blur);
          const Eigen::Vector2d centre = MapPoint(TagToImage(truth), 0, 0);
          TagModelFit fit;
          ASSERT_TRUE(FitTagModel(image.view(), Moved(truth, 0.3), pattern, {}, &fit));
          EXPECT_LT((fit.centre_px - centre).norm(), 0.03);
          for (int k = 0; k < 4; ++k) EXPECT_LT((fit.corners_px[k] - truth[k]).norm(), 0.15);
          EXPECT_GT(fit.contrast, 150);
          EXPECT_NEAR(std::sqrt(fit.blur_px2.trace() / 2), blur, 0.25);
          if (blur == 0) continue;
          ++blurred;
          fit_sum += (fit.centre_px - centre).norm();
          TagDetection d;
          if (RemeasureTag(image.view(), Moved(truth, 0.3), pattern, {}, &d))
            remeasure_sum += (d.centre_px - centre).norm(), ++remeasured;
        }
  // Blurred: the fit is several times closer than the crossings.
  ASSERT_GT(remeasured, 0);
  EXPECT_LT(fit_sum / blurred, 0.3 * remeasure_sum / remeasured);
}

// Tag 5, square-on, side_px across its black square, turned by angle_deg,
// centred at `centre`, drawn blurred by blur_px.
struct DrawnTag {
  TagPattern pattern;
  std::array<Eigen::Vector2d, 4> corners;
  GrayImage image;
};

DrawnTag DrawTag5(const Eigen::Vector2d& centre, double side_px, double angle_deg, double blur_px) {
  DrawnTag d{PatternOf(TagFamily("tag36h11"), 5), Corners(centre, side_px, 1.0, angle_deg, 0), {}};
  d.image = Draw(d.pattern, d.corners, blur_px);
  return d;
}

// A limb over half the tag, the corners given a quarter turn (another
// pattern where the pixels are) or another id: the pattern does not explain
// the pixels, and the fit is refused rather than bent to them. At the
// image's edge the margin is not all in view: refused too.
TEST(TagModelFit, RefusesWhatThePatternDoesNotExplain) {
  const DrawnTag tag = DrawTag5({80.3, 60.6}, 24, 17, 0.5);
  TagModelFit fit;
  ASSERT_TRUE(FitTagModel(tag.image.view(), tag.corners, tag.pattern, {}, &fit));
  GrayImage covered = tag.image;
  for (int v = 0; v < kHeight; ++v)
    for (int u = 0; u < 80; ++u) covered.pixels[static_cast<size_t>(v) * kWidth + u] = 90;
  EXPECT_FALSE(FitTagModel(covered.view(), tag.corners, tag.pattern, {}, &fit)) << "half covered";
  const std::array<Eigen::Vector2d, 4> turned = {tag.corners[1], tag.corners[2], tag.corners[3], tag.corners[0]};
  EXPECT_FALSE(FitTagModel(tag.image.view(), turned, tag.pattern, {}, &fit)) << "a quarter turn";
  EXPECT_FALSE(FitTagModel(tag.image.view(), tag.corners, PatternOf(TagFamily("tag36h11"), 6), {}, &fit))
      << "another id";
  const DrawnTag at_edge = DrawTag5({12.0, 60.6}, 24, 0, 0.5);
  EXPECT_FALSE(FitTagModel(at_edge.image.view(), at_edge.corners, at_edge.pattern, {}, &fit)) << "at the edge";
}

// A tracked tag's fit starts from its last fit's shift from the given
// corners: from there it reaches the same corners as from the given ones
// (within the corner tolerance's few thousandths), while the shift that
// refuses a fit is still measured from the given corners: given corners
// 1 px off (a third of a 3 px cell) are refused however close the start.
TEST(TagModelFit, StartsFromAShiftAndRefusesFromTheGivenCorners) {
  const DrawnTag tag = DrawTag5({80.3, 60.6}, 24, 17, 0.5);
  const std::array<Eigen::Vector2d, 4> given = Moved(tag.corners, 0.3);
  TagModelFit from_given, from_shift;
  ASSERT_TRUE(FitTagModel(tag.image.view(), given, tag.pattern, {}, &from_given));
  TagModelFitOptions shifted;
  for (int k = 0; k < 4; ++k) shifted.starting_shift_px[k] = tag.corners[k] - given[k] + Eigen::Vector2d(0.02, -0.01);
  ASSERT_TRUE(FitTagModel(tag.image.view(), given, tag.pattern, shifted, &from_shift));
  EXPECT_LT((from_shift.centre_px - from_given.centre_px).norm(), 0.005);
  EXPECT_LT((from_shift.centre_px - MapPoint(TagToImage(tag.corners), 0, 0)).norm(), 0.01);
  const std::array<Eigen::Vector2d, 4> far = Moved(tag.corners, 1.0);
  TagModelFitOptions from_truth;
  for (int k = 0; k < 4; ++k) from_truth.starting_shift_px[k] = tag.corners[k] - far[k];
  EXPECT_FALSE(FitTagModel(tag.image.view(), far, tag.pattern, from_truth, &from_shift));
}

// A blur beyond max_blur_px (1 px) is refused: the Gaussian would stand for
// a long motion blur it does not match. Allowed, the same tag is fitted.
TEST(TagModelFit, RefusesABlurBeyondItsLimit) {
  const DrawnTag tag = DrawTag5({80.3, 60.6}, 32, 17, 1.6);
  TagModelFit fit;
  EXPECT_FALSE(FitTagModel(tag.image.view(), tag.corners, tag.pattern, {}, &fit));
  TagModelFitOptions allowed;
  allowed.max_blur_px = 3.0;
  ASSERT_TRUE(FitTagModel(tag.image.view(), tag.corners, tag.pattern, allowed, &fit));
  EXPECT_NEAR(std::sqrt(fit.blur_px2.trace() / 2), 1.6, 0.2);
}

}  // namespace
}  // namespace dltsync
