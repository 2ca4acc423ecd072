#include "dltsync/detect/changed_area.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace dltsync {

void ChangedArea::Look(const GrayView& image) {
  const int columns = (image.width + kBlockPx - 1) / kBlockPx, rows = (image.height + kBlockPx - 1) / kBlockPx;
  if (image.width != width_ || image.height != height_) searched_.clear();
  width_ = image.width, height_ = image.height, columns_ = columns, rows_ = rows;
  now_.assign(static_cast<size_t>(columns) * rows, {});
  const float never = std::numeric_limits<float>::quiet_NaN();
  if (searched_.empty()) searched_.assign(now_.size(), {never, never});
  if (now_.empty()) return;
  const cv::Mat pixels(image.height, image.width, CV_8U, const_cast<std::uint8_t*>(image.data),
                       static_cast<size_t>(image.stride_bytes));
  cv::Mat grey, means, squares;
  pixels.convertTo(grey, CV_32F);
  cv::resize(grey, means, cv::Size(columns, rows), 0, 0, cv::INTER_AREA);  // area means
  cv::resize(grey.mul(grey), squares, cv::Size(columns, rows), 0, 0, cv::INTER_AREA);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < columns; ++c) {
      const float m = means.at<float>(r, c);
      now_[static_cast<size_t>(r) * columns + c] = {m, std::sqrt(std::max(0.0f, squares.at<float>(r, c) - m * m))};
    }
}

ChangedArea::BlockRange ChangedArea::BlocksInside(const PixelBox& box) const {
  const double bw = static_cast<double>(width_) / columns_, bh = static_cast<double>(height_) / rows_;
  return {static_cast<int>(std::ceil(box.u0 / bw)), static_cast<int>(std::ceil(box.v0 / bh)),
          std::min(columns_, static_cast<int>(std::floor(box.u1 / bw))),
          std::min(rows_, static_cast<int>(std::floor(box.v1 / bh)))};
}

PixelBox ChangedArea::PixelsOf(const BlockRange& b) const {
  const double bw = static_cast<double>(width_) / columns_, bh = static_cast<double>(height_) / rows_;
  return {std::max(0, static_cast<int>(std::floor(b.c0 * bw))), std::max(0, static_cast<int>(std::floor(b.r0 * bh))),
          std::min(width_, static_cast<int>(std::ceil(b.c1 * bw))),
          std::min(height_, static_cast<int>(std::ceil(b.r1 * bh)))};
}

std::vector<PixelBox> ChangedArea::Changed(int grow_px) const {
  if (now_.empty()) return {};
  // The whole image's change of brightness, now = gain x searched + shift:
  // a least-squares line over the blocks searched before, fitted again
  // twice over those within the mean's threshold of the last (the moving
  // tags' blocks are outliers; OpenCV's Huber fit did the same at 20 times
  // the cost).
  std::vector<cv::Point2f> pairs;
  for (size_t i = 0; i < now_.size(); ++i)
    if (std::isfinite(searched_[i].mean)) pairs.emplace_back(searched_[i].mean, now_[i].mean);
  double gain = 1.0, shift = 0.0;
  for (int fit = 0; fit < 3 && pairs.size() >= 2; ++fit) {
    cv::Vec4f line;  // direction (vx, vy) through (x0, y0)
    cv::fitLine(pairs, line, cv::DIST_L2, 0, 0.01, 0.01);
    if (std::abs(line[0]) < 1e-6) break;
    gain = line[1] / line[0], shift = line[3] - gain * line[2];
    pairs.erase(std::remove_if(pairs.begin(), pairs.end(),
                               [&](const cv::Point2f& p) {
                                 return std::abs(p.y - gain * p.x - shift) > kMeanChanges * min_change_grey_;
                               }),
                pairs.end());
  }
  cv::Mat changed(rows_, columns_, CV_8U);
  for (int r = 0; r < rows_; ++r)
    for (int c = 0; c < columns_; ++c) {
      const size_t i = static_cast<size_t>(r) * columns_ + c;
      const BlockStats& now = now_[i];
      const BlockStats& then = searched_[i];
      changed.at<std::uint8_t>(r, c) = !std::isfinite(then.mean) ||
                                       std::abs(now.spread - gain * then.spread) > min_change_grey_ ||
                                       std::abs(now.mean - gain * then.mean - shift) > kMeanChanges * min_change_grey_;
    }
  // Pieces a block apart are one (a moving tag's change comes in patches:
  // its cells), each boxed and grown by grow_px.
  cv::dilate(changed, changed, cv::Mat::ones(3, 3, CV_8U));
  cv::Mat labels, stats, centroids;
  const int pieces = cv::connectedComponentsWithStats(changed, labels, stats, centroids, 8, CV_32S);
  std::vector<PixelBox> boxes;
  for (int k = 1; k < pieces; ++k) {
    const int c0 = stats.at<int>(k, cv::CC_STAT_LEFT), r0 = stats.at<int>(k, cv::CC_STAT_TOP);
    PixelBox box =
        PixelsOf({c0, r0, c0 + stats.at<int>(k, cv::CC_STAT_WIDTH), r0 + stats.at<int>(k, cv::CC_STAT_HEIGHT)});
    box = {std::max(0, box.u0 - grow_px), std::max(0, box.v0 - grow_px), std::min(width_, box.u1 + grow_px),
           std::min(height_, box.v1 + grow_px)};
    boxes.push_back(box);
  }
  return boxes;
}

void ChangedArea::MarkSearched(const PixelBox& box) {
  const BlockRange b = BlocksInside(box);
  for (int r = std::max(0, b.r0); r < b.r1; ++r)
    for (int c = std::max(0, b.c0); c < b.c1; ++c) {
      const size_t i = static_cast<size_t>(r) * columns_ + c;
      searched_[i] = now_[i];
    }
}

}  // namespace dltsync
