// The closed-form tag-to-image homography against a linear solve (the 8x8
// system of the same four correspondences, by OpenCV's cv::solve).
#include "dltsync/detect/tag_homography.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "dltsync/core/random_draws.h"

namespace dltsync {
namespace {

TEST(TagHomography, MapsThePlanesCornersToTheTagsAndAgreesWithALinearSolve) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> jitter(-12.0, 12.0);
  const double unit[4][2] = {{-1, 1}, {1, 1}, {1, -1}, {-1, -1}};
  for (int trial = 0; trial < 50; ++trial) {
    // A 40 px square near (300, 200), its corners moved: a tag in perspective.
    std::array<Eigen::Vector2d, 4> corners;
    for (int k = 0; k < 4; ++k)
      corners[k] = Eigen::Vector2d(300 + 20 * unit[k][0], 200 - 20 * unit[k][1]) + DrawVector2(jitter, random);
    const Eigen::Matrix3d h = TagToImage(corners);
    for (int k = 0; k < 4; ++k) EXPECT_LT((MapPoint(h, unit[k][0], unit[k][1]) - corners[k]).norm(), 1e-9);
    cv::Point2d from[4], to[4];
    for (int k = 0; k < 4; ++k) from[k] = {unit[k][0], unit[k][1]}, to[k] = {corners[k].x(), corners[k].y()};
    cv::Mat a(8, 8, CV_64F, cv::Scalar(0)), b(8, 1, CV_64F);
    for (int k = 0; k < 4; ++k) {
      const double x = from[k].x, y = from[k].y, u = to[k].x, v = to[k].y;
      const double row_u[8] = {x, y, 1, 0, 0, 0, -u * x, -u * y}, row_v[8] = {0, 0, 0, x, y, 1, -v * x, -v * y};
      for (int j = 0; j < 8; ++j) a.at<double>(2 * k, j) = row_u[j], a.at<double>(2 * k + 1, j) = row_v[j];
      b.at<double>(2 * k) = u, b.at<double>(2 * k + 1) = v;
    }
    cv::Mat solved;
    ASSERT_TRUE(cv::solve(a, b, solved, cv::DECOMP_LU));
    Eigen::Matrix3d linear;
    linear << solved.at<double>(0), solved.at<double>(1), solved.at<double>(2), solved.at<double>(3),
        solved.at<double>(4), solved.at<double>(5), solved.at<double>(6), solved.at<double>(7), 1.0;
    for (const double x : {-0.75, 0.0, 0.3})
      for (const double y : {-0.5, 0.1, 0.9})
        EXPECT_LT((MapPoint(h, x, y) - MapPoint(linear, x, y)).norm(), 1e-9) << "trial " << trial;
  }
}

}  // namespace
}  // namespace dltsync
