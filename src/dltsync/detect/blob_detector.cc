#include "dltsync/detect/blob_detector.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace dltsync {

bool BlobOptions::IsValid(std::string* error) const {
  if (!(min_contrast > 0) || background_window_px < 3 || background_window_px % 2 == 0 || !(min_area_px >= 1) ||
      !(max_area_px >= min_area_px) || !(min_fill > 0 && min_fill <= 1)) {
    *error =
        "blob options: min_contrast > 0, an odd background window of 3 px or more, 1 <= min_area <= max_area, "
        "min_fill in (0, 1]";
    return false;
  }
  return true;
}

std::vector<Blob> DetectBlobs(const GrayView& image, const BlobOptions& options) {
  std::vector<Blob> blobs;
  if (image.width < 3 || image.height < 3 || image.data == nullptr) return blobs;
  const cv::Mat gray(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.data), image.stride_bytes);
  cv::Mat background;
  cv::blur(gray, background, cv::Size(options.background_window_px, options.background_window_px), cv::Point(-1, -1),
           cv::BORDER_REPLICATE);
  cv::Mat contrast;  // signed: towards the blobs' polarity
  if (options.bright)
    cv::subtract(gray, background, contrast, cv::noArray(), CV_16S);
  else
    cv::subtract(background, gray, contrast, cv::noArray(), CV_16S);
  const cv::Mat mask = contrast >= options.min_contrast;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  const double sign = options.bright ? 1.0 : -1.0;
  for (int k = 1; k < n; ++k) {
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (area < options.min_area_px || area > options.max_area_px) continue;
    const int x0 = stats.at<int>(k, cv::CC_STAT_LEFT), y0 = stats.at<int>(k, cv::CC_STAT_TOP);
    const int w = stats.at<int>(k, cv::CC_STAT_WIDTH), h = stats.at<int>(k, cv::CC_STAT_HEIGHT);
    const Eigen::Vector2d middle(centroids.at<double>(k, 0), centroids.at<double>(k, 1));
    // The enclosing circle about the centroid (pixel centres, plus half a pixel).
    double reach2 = 0.0;
    for (int y = y0; y < y0 + h; ++y)
      for (int x = x0; x < x0 + w; ++x)
        if (labels.at<int>(y, x) == k) reach2 = std::max(reach2, (Eigen::Vector2d(x, y) - middle).squaredNorm());
    const double radius = std::sqrt(reach2) + 0.5;
    if (area < options.min_fill * M_PI * radius * radius) continue;
    // The ring beyond the disc and its 2 px margin gives the local level b.
    const double inner = radius + 2.0, outer = radius + 4.0;
    const int u0 = static_cast<int>(std::floor(middle.x() - outer)),
              u1 = static_cast<int>(std::ceil(middle.x() + outer));
    const int v0 = static_cast<int>(std::floor(middle.y() - outer)),
              v1 = static_cast<int>(std::ceil(middle.y() + outer));
    if (u0 < 0 || v0 < 0 || u1 >= image.width || v1 >= image.height) continue;  // cut by the image border
    // The local level: a plane fitted to the ring (least squares), so that a
    // background that slopes across the blob does not pull its centre.
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    int ring = 0;
    for (int y = v0; y <= v1; ++y)
      for (int x = u0; x <= u1; ++x) {
        const Eigen::Vector2d off = Eigen::Vector2d(x, y) - middle;
        const double d = off.norm();
        if (d <= inner || d > outer) continue;
        const Eigen::Vector3d a(1.0, off.x(), off.y());
        ata += a * a.transpose(), atb += a * static_cast<double>(image.at(x, y));
        ++ring;
      }
    if (ring < 8) continue;
    const Eigen::Vector3d plane = ata.ldlt().solve(atb);
    double sum_w = 0.0, peak = 0.0;
    Eigen::Vector2d sum_wx(0, 0);
    for (int y = v0; y <= v1; ++y)
      for (int x = u0; x <= u1; ++x) {
        const Eigen::Vector2d off = Eigen::Vector2d(x, y) - middle;
        if (off.norm() > inner) continue;
        const double level = plane[0] + plane[1] * off.x() + plane[2] * off.y();
        const double wgt = std::max(0.0, sign * (image.at(x, y) - level));
        sum_w += wgt, sum_wx += wgt * Eigen::Vector2d(x, y), peak = std::max(peak, wgt);
      }
    if (!(sum_w > 0.0)) continue;
    blobs.push_back({sum_wx / sum_w, static_cast<double>(area), radius, peak});
  }
  return blobs;
}

}  // namespace dltsync
