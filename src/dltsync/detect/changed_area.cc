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
  // Each block's sum and sum of squares, row by row (in place: a float copy
  // of a 1080p frame for OpenCV's area means cost more than the search it
  // saved, most of it in page faults).
  std::vector<std::uint32_t> sums(static_cast<size_t>(columns)), squares(static_cast<size_t>(columns));
  for (int br = 0; br < rows; ++br) {
    std::fill(sums.begin(), sums.end(), 0u);
    std::fill(squares.begin(), squares.end(), 0u);
    const int v0 = br * kBlockPx, v1 = std::min(image.height, v0 + kBlockPx);
    for (int v = v0; v < v1; ++v) {
      const std::uint8_t* row = image.data + static_cast<long>(v) * image.stride_bytes;
      // A block's 8 pixels of the row at a time: a fixed-length loop the
      // compiler unrolls. One pixel at a time into its block's sums cost
      // twice as much (2.5% of detect's samples, against 1.1%).
      for (int c = 0; c < columns; ++c) {
        const int u0 = c * kBlockPx, u1 = std::min(image.width, u0 + kBlockPx);
        std::uint32_t sum = 0, square = 0;
        if (u1 - u0 == kBlockPx) {
          for (int k = 0; k < kBlockPx; ++k) sum += row[u0 + k], square += row[u0 + k] * row[u0 + k];
        } else {
          for (int u = u0; u < u1; ++u) sum += row[u], square += row[u] * row[u];
        }
        sums[c] += sum;
        squares[c] += square;
      }
    }
    for (int c = 0; c < columns; ++c) {
      const double n = static_cast<double>(v1 - v0) * (std::min(image.width, (c + 1) * kBlockPx) - c * kBlockPx);
      const double mean = sums[c] / n, variance = squares[c] / n - mean * mean;
      now_[static_cast<size_t>(br) * columns + c] = {static_cast<float>(mean),
                                                     static_cast<float>(std::sqrt(std::max(0.0, variance)))};
    }
  }
}

ChangedArea::BlockRange ChangedArea::BlocksInside(const PixelBox& box) const {
  // Block c holds pixels [8 c, 8 c + 8), the last ones cut by the image's edge.
  const auto last = [](int end, int extent, int blocks) { return end >= extent ? blocks : end / kBlockPx; };
  return {(box.u0 + kBlockPx - 1) / kBlockPx, (box.v0 + kBlockPx - 1) / kBlockPx, last(box.u1, width_, columns_),
          last(box.v1, height_, rows_)};
}

ChangedArea::BlockRange ChangedArea::BlocksTouching(const PixelBox& box) const {
  return {std::max(0, box.u0 / kBlockPx), std::max(0, box.v0 / kBlockPx),
          std::min(columns_, (box.u1 + kBlockPx - 1) / kBlockPx), std::min(rows_, (box.v1 + kBlockPx - 1) / kBlockPx)};
}

PixelBox ChangedArea::PixelsOf(const BlockRange& b) const {
  return {b.c0 * kBlockPx, b.r0 * kBlockPx, std::min(width_, b.c1 * kBlockPx), std::min(height_, b.r1 * kBlockPx)};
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

void ChangedArea::Forget(const PixelBox& box) {
  if (searched_.empty()) return;
  const float never = std::numeric_limits<float>::quiet_NaN();
  const BlockRange b = BlocksTouching(box);
  for (int r = b.r0; r < b.r1; ++r)
    for (int c = b.c0; c < b.c1; ++c) searched_[static_cast<size_t>(r) * columns_ + c] = {never, never};
}

}  // namespace dltsync
