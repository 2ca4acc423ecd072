// Plain 8-bit gray images: a non-owning view (width, height, stride, buffer)
// that wraps a decoder's luma plane or a cv::Mat without copying, an
// owning buffer for the renderer, and a view that shares the ownership of
// its pixels (a decoded frame kept without a copy). Row r starts at
// data + r * stride_bytes.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

namespace dltsync {

struct GrayView {
  int width = 0;
  int height = 0;
  int stride_bytes = 0;
  const std::uint8_t* data = nullptr;  // may be null only when width or height is 0

  std::uint8_t at(int u, int v) const { return data[static_cast<long>(v) * stride_bytes + u]; }
};

struct GrayImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  // row-major, stride == width

  GrayImage() = default;
  GrayImage(int w, int h, std::uint8_t fill = 0) : width(w), height(h), pixels(static_cast<size_t>(w) * h, fill) {}
  GrayView view() const { return {width, height, width, pixels.data()}; }
  // Becomes a copy of v (its buffer reused when large enough).
  void Assign(const GrayView& v) {
    width = v.width;
    height = v.height;
    pixels.resize(static_cast<size_t>(v.width) * v.height);
    for (int r = 0; r < v.height; ++r)
      std::copy_n(v.data + static_cast<long>(r) * v.stride_bytes, v.width,
                  pixels.begin() + static_cast<long>(r) * v.width);
  }
};

// A view and, where its source gives one, a share in the ownership of its
// pixels (a decoder's reference to its frame): while any copy of it lives,
// view stays valid and unchanged. Without an owner it is a plain view, valid
// as long as its source.
struct SharedGray {
  GrayView view;
  std::shared_ptr<const void> owner;

  SharedGray() = default;
  SharedGray(const GrayView& v, std::shared_ptr<const void> o = nullptr) : view(v), owner(std::move(o)) {}
  // This, where it owns its pixels; else a copy of them that does.
  SharedGray Kept() const {
    if (owner) return *this;
    auto copy = std::make_shared<GrayImage>();
    copy->Assign(view);
    return {copy->view(), copy};
  }
};

}  // namespace dltsync
