#include "dltsync/detect/plate_overlap.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "dltsync/detect/tag_homography.h"

namespace dltsync {
namespace {

constexpr double kOverlapWidthPx = 0.5;
constexpr double kFrontMismatch = 0.25;

std::vector<cv::Point2f> AsPolygon(const std::array<Eigen::Vector2d, 4>& corners) {
  std::vector<cv::Point2f> polygon;
  for (const Eigen::Vector2d& c : corners) polygon.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()));
  return polygon;
}

bool BoxesMeet(const std::array<Eigen::Vector2d, 4>& a, const std::array<Eigen::Vector2d, 4>& b) {
  Eigen::Vector2d a_lo = a[0], a_hi = a[0], b_lo = b[0], b_hi = b[0];
  for (int k = 1; k < 4; ++k) {
    a_lo = a_lo.cwiseMin(a[k]), a_hi = a_hi.cwiseMax(a[k]);
    b_lo = b_lo.cwiseMin(b[k]), b_hi = b_hi.cwiseMax(b[k]);
  }
  return a_lo.x() < b_hi.x() && b_lo.x() < a_hi.x() && a_lo.y() < b_hi.y() && b_lo.y() < a_hi.y();
}

bool LeavesImage(const std::array<Eigen::Vector2d, 4>& plate, int width, int height) {
  return std::any_of(plate.begin(), plate.end(), [&](const Eigen::Vector2d& c) {
    return c.x() < -0.5 || c.y() < -0.5 || c.x() > width - 0.5 || c.y() > height - 0.5;
  });
}

// How far the image departs from a tag's own pattern over a polygon of it:
// the mean |observed - predicted| over the polygon's pixels, in units of
// the tag's contrast (its white level less its black, from the centres of
// its cells). Pixels within 0.2 of a cell of a cell's edge are not used
// (blurred in any image). NaN when too few pixels remain or the tag shows no
// contrast.
double PatternMismatch(const TagDetection& tag, const TagFamily& family, const GrayView& image,
                       const std::vector<cv::Point2f>& polygon) {
  int total = 0, at_border = 0;
  const std::vector<unsigned char> cells = family.Pattern(tag.id, &total, &at_border);
  const double s = static_cast<double>(total) / at_border;
  const Eigen::Matrix3d to_image = TagToImage(tag.corners_px), to_tag = to_image.inverse();
  const auto sample = [&](double u, double v) -> double {
    const int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
    return iu >= 0 && iv >= 0 && iu < image.width && iv < image.height ? image.at(iu, iv) : NAN;
  };
  // The levels, from every cell's centre (tag plane y down the pattern's rows).
  double black = 0, white = 0;
  int n_black = 0, n_white = 0;
  for (int r = 0; r < total; ++r)
    for (int c = 0; c < total; ++c) {
      const Eigen::Vector2d px = MapPoint(to_image, (c + 0.5) * 2 * s / total - s, (r + 0.5) * 2 * s / total - s);
      const double value = sample(px.x(), px.y());
      if (std::isnan(value) ||
          cv::pointPolygonTest(polygon, cv::Point2f(static_cast<float>(px.x()), static_cast<float>(px.y())), false) >=
              0)
        continue;
      if (cells[r * total + c] < 128)
        black += value, ++n_black;
      else
        white += value, ++n_white;
    }
  if (n_black == 0 || n_white == 0) return NAN;
  black /= n_black, white /= n_white;
  if (white - black < 10) return NAN;
  const cv::Rect box = cv::boundingRect(polygon);
  double sum = 0;
  int n = 0;
  for (int v = box.y; v <= box.y + box.height; ++v)
    for (int u = box.x; u <= box.x + box.width; ++u) {
      const cv::Point2f p(static_cast<float>(u), static_cast<float>(v));
      if (cv::pointPolygonTest(polygon, p, false) < 0 || std::isnan(sample(u, v))) continue;
      const Eigen::Vector2d in_tag = MapPoint(to_tag, u, v);
      const double cx = (in_tag.x() + s) / (2 * s) * total, cy = (in_tag.y() + s) / (2 * s) * total;
      const double fx = cx - std::floor(cx), fy = cy - std::floor(cy);
      if (cx < 0 || cy < 0 || cx >= total || cy >= total || std::min({fx, 1 - fx, fy, 1 - fy}) < 0.2) continue;
      const double predicted = cells[static_cast<int>(cy) * total + static_cast<int>(cx)] < 128 ? black : white;
      sum += std::abs(sample(u, v) - predicted) / (white - black);
      ++n;
    }
  return n >= 5 ? sum / n : NAN;
}

}  // namespace

std::array<Eigen::Vector2d, 4> PlateCorners(const TagDetection& tag, double plate_scale) {
  // libapriltag's corner order: (-1, 1), (1, 1), (1, -1), (-1, -1) in the
  // tag's plane; the order does not matter as long as it is the same here.
  const Eigen::Matrix3d h = TagToImage(tag.corners_px);
  const double unit[4][2] = {{-1, 1}, {1, 1}, {1, -1}, {-1, -1}};
  std::array<Eigen::Vector2d, 4> plate;
  for (int k = 0; k < 4; ++k) plate[k] = MapPoint(h, plate_scale * unit[k][0], plate_scale * unit[k][1]);
  return plate;
}

std::vector<bool> PlatesNotWhollyInView(const std::vector<TagDetection>& detections, const TagFamily& family,
                                        const GrayView& image) {
  std::vector<std::array<Eigen::Vector2d, 4>> plates;
  for (const TagDetection& d : detections) plates.push_back(PlateCorners(d, family.plate_scale()));
  std::vector<bool> flags(detections.size(), false);
  for (size_t i = 0; i < plates.size(); ++i) {
    if (LeavesImage(plates[i], image.width, image.height)) flags[i] = true;
    for (size_t j = i + 1; j < plates.size(); ++j) {
      if (!BoxesMeet(plates[i], plates[j])) continue;
      std::vector<cv::Point2f> common;
      const double area = cv::intersectConvexConvex(AsPolygon(plates[i]), AsPolygon(plates[j]), common, true);
      // A strip of width w and length L: area w L, perimeter about 2 L.
      if (!(area > 0 && area / (0.5 * cv::arcLength(common, true)) > kOverlapWidthPx)) continue;
      const double mismatch_i = PatternMismatch(detections[i], family, image, common);
      const double mismatch_j = PatternMismatch(detections[j], family, image, common);
      const bool i_shows = mismatch_i <= kFrontMismatch, j_shows = mismatch_j <= kFrontMismatch;
      // One plate shows its own pattern there and the other does not: the
      // first is in front. Else which is cannot be told.
      if (!(i_shows && !j_shows)) flags[i] = true;
      if (!(j_shows && !i_shows)) flags[j] = true;
    }
  }
  return flags;
}

}  // namespace dltsync
