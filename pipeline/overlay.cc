#include "pipeline/overlay.h"

#include <opencv2/imgproc.hpp>

#include "pipeline/digitise.h"

namespace dltsync {

bool OverlayWriter::Write(const DecodedFrame& frame, const std::vector<DetectedRow>& rows, std::string* error) {
  const int w = frame.gray.view.width & ~1, h = frame.gray.view.height & ~1;
  if (!writer_) {
    VideoWriterOptions o;
    o.width = w;
    o.height = h;
    o.crf = 23;
    writer_ = std::make_unique<VideoWriter>();
    if (!writer_->Open(path_, o, error)) return false;
  }
  cv::Mat image(h, w, CV_8UC1);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) image.at<std::uint8_t>(v, u) = frame.gray.view.at(u, v);
  for (const DetectedRow& d : rows) {
    const DigitisedRow& r = d.row;
    const cv::Point2f p(static_cast<float>(r.u_px), static_cast<float>(FieldRow(r.v_px, frame.field_parity)));
    auto& trail = trails_[r.marker];
    trail.push_back(p);
    while (trail.size() > 50) trail.pop_front();
    for (size_t k = 1; k < trail.size(); ++k) cv::line(image, trail[k - 1], trail[k], cv::Scalar(255), 1);
    cv::circle(image, p, 6, cv::Scalar(255), 2);
    cv::circle(image, p, 7, cv::Scalar(0), 1);
    cv::putText(image, r.marker, p + cv::Point2f(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255), 1);
  }
  return writer_->Write({w, h, static_cast<int>(image.step), image.data}, error);
}

bool OverlayWriter::Close(std::string* error) {
  if (!writer_) return true;
  const bool ok = writer_->Close(error);
  writer_.reset();
  return ok;
}

}  // namespace dltsync
