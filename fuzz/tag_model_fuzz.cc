// Fuzzes the tag model fit (detect/tag_model_fit.h) on arbitrary pixels and
// corner guesses, as --tag-centres model meets them in users' frames: the
// first byte picks the image's side (16 to 79 px), the next 16 the four
// corners (each coordinate two bytes: quarter pixels, then 1/1024 px), one
// more the tag36h11 id; the rest are the pixels, repeated to fill the image. A fit
// it accepts must be finite and near the corners given.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "dltsync/detect/tag_model_fit.h"
#include "dltsync/markers/tag_family.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t kHeader = 18;
  if (size <= kHeader) return 0;
  static const dltsync::TagFamily family("tag36h11");
  const int side = 16 + data[0] % 64;
  std::array<Eigen::Vector2d, 4> corners;
  for (int k = 0; k < 4; ++k)
    corners[k] = Eigen::Vector2d(data[1 + 4 * k] / 4.0 + data[2 + 4 * k] / 1024.0,
                                 data[3 + 4 * k] / 4.0 + data[4 + 4 * k] / 1024.0);
  const dltsync::TagPattern pattern = dltsync::PatternOf(family, data[17] % 587);
  dltsync::GrayImage image(side, side);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = data[kHeader + i % (size - kHeader)];
  dltsync::TagModelFit fit;
  if (!dltsync::FitTagModel(image.view(), corners, pattern, {}, &fit)) return 0;
  for (int k = 0; k < 4; ++k)
    if (!fit.corners_px[k].allFinite() || (fit.corners_px[k] - corners[k]).norm() > 64) std::abort();
  if (!fit.centre_px.allFinite() || !std::isfinite(fit.residual_rms)) std::abort();
  return 0;
}
