// ArUco markers and ChArUco board corners through OpenCV's aruco module (the
// contrib function API of OpenCV 4.6), for users whose boards are ArUco.
// Coordinates in OpenCV's (and dltsync's) pixel convention. Markers are named
// aruco<ID> (their centre, the mean of the 4 corners); board corners
// charuco<ID>, OpenCV's chessboard-corner ids (row-major from the board's
// origin), found by interpolateCornersCharuco and refined by cornerSubPix.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "dltsync/core/image.h"

namespace dltsync {

struct CharucoBoardSpec {
  int squares_x = 0, squares_y = 0;  // squares across and down
  double square_m = 0.0, marker_m = 0.0;
  std::string dictionary = "DICT_4X4_50";  // any cv::aruco::PREDEFINED_DICTIONARY_NAME
  bool inverted = false;                   // white markers on black: the image is inverted before detection

  // "COLSxROWS:SQUARE_M:MARKER_M:DICT[:inverted]", e.g. "4x5:0.054:0.0405:DICT_4X4_1000:inverted".
  static bool Parse(const std::string& text, CharucoBoardSpec* spec, std::string* error);
};

struct ArucoPoint {
  std::string name;  // aruco<ID> or charuco<ID>
  Eigen::Vector2d uv_px;
};

class CharucoDetector {
 public:
  // board: with squares_x == 0, ArUco markers of spec.dictionary only.
  explicit CharucoDetector(const CharucoBoardSpec& board);
  ~CharucoDetector();
  bool ok() const;
  std::vector<ArucoPoint> Detect(const GrayView& image) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dltsync
