// The ChArUco wrapper on a board drawn by OpenCV itself: every inner corner
// found, where the drawing puts it, named charuco<ID>; markers aruco<ID>.
#include <gtest/gtest.h>

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgproc.hpp>

#include "dltsync/detect/charuco_detector.h"

namespace dltsync {
namespace {

TEST(CharucoDetector, FindsEveryCornerOfADrawnBoard) {
  CharucoBoardSpec spec;
  std::string error;
  ASSERT_TRUE(CharucoBoardSpec::Parse("5x7:0.04:0.03:DICT_4X4_50", &spec, &error)) << error;
  auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  auto board = cv::aruco::CharucoBoard::create(5, 7, 0.04f, 0.03f, dictionary);
  // 100 px per square, a 50 px white margin all round.
  cv::Mat drawn;
  board->draw(cv::Size(500, 700), drawn, 0, 1);
  cv::Mat image(800, 600, CV_8UC1, cv::Scalar(255));
  drawn.copyTo(image(cv::Rect(50, 50, 500, 700)));
  cv::GaussianBlur(image, image, cv::Size(3, 3), 0.8);  // soften the edges, as a lens would
  const CharucoDetector detector(spec);
  ASSERT_TRUE(detector.ok());
  const auto points = detector.Detect({image.cols, image.rows, static_cast<int>(image.step), image.data});
  int corners = 0, markers = 0;
  for (const ArucoPoint& p : points) {
    if (p.name.rfind("charuco", 0) == 0) {
      const int id = std::stoi(p.name.substr(7));
      // Inner corner id = row * (squares_x - 1) + column, at the square edges:
      // pixel edge 50 + 100 (column + 1), whose centre coordinate is 0.5 less.
      const double u = 50 + 100 * (id % 4 + 1) - 0.5, v = 50 + 100 * (id / 4 + 1) - 0.5;
      EXPECT_NEAR(p.uv_px.x(), u, 0.2) << p.name;
      EXPECT_NEAR(p.uv_px.y(), v, 0.2) << p.name;
      ++corners;
    } else {
      ++markers;
    }
  }
  EXPECT_EQ(corners, 4 * 6);
  EXPECT_EQ(markers, 17);  // 5 x 7 squares, half of them (rounded down) hold a marker
  EXPECT_FALSE(CharucoBoardSpec::Parse("5x7:0.04", &spec, &error));
  EXPECT_FALSE(CharucoBoardSpec::Parse("5x7:0.04:0.05:DICT_4X4_50", &spec, &error));  // marker larger than square
}

}  // namespace
}  // namespace dltsync
