// The decoder's frame buffers, on transparent huge pages.
//
// FFmpeg's decoders take each frame's planes through
// AVCodecContext::get_buffer2. Its default keeps a pool a plane, each buffer
// allocated alone (av_malloc, then zeroed) in 4 KB pages. A video digitised
// here holds 25 to 30 frames at once (decoded ahead, and held by the tag
// tracker's look-back), so the pools grow to that many buffers, and each 4
// KB page costs a page fault at its first touch (about 4 us on a virtual
// machine): on the gym-like 720p clip about 1.3 ms a frame held, more than
// decoding the frame (16 more frames decoded ahead: 3.7 thousand more
// faults, detect 0.72-0.73 -> 0.74-0.75 s).
//
// FramePool lays the planes out as the default does (avcodec_align_dimensions2
// for the decoder's padding and stride alignment, linesizes widened until
// every plane's is aligned, 16 + 63 bytes more at each plane's end for
// SIMD reads past it), but carves them, 64-byte aligned, from slabs of
// kSlabBytes mapped at once (mmap: zero, as the default's are) and advised
// as huge pages (madvise MADV_HUGEPAGE: 2 MB pages where the kernel's
// transparent_hugepage is "always" or "madvise", 4 KB pages as before where
// it is "never"). The buffers go back to FFmpeg's own pools
// (AVBufferPool), one a plane, and are reused from there; a slab is
// unmapped when the pool has closed and its last buffer is freed, which may
// be after the decoder is gone (a frame held by a consumer).
//
// Frames the layout does not describe (hardware frames, palettes, decoders
// without AV_CODEC_CAP_DR1) are left to FFmpeg's default.
//
// Measured on the gym-like 720p clip (perf stat -r 5, alternated): 26.7 ->
// 19.5 thousand page faults, detect 0.737-0.743 -> 0.714-0.727 s, the same
// CSV; peak memory 128 -> 130 MB, and at 1080p 175 -> 186 MB (a 2 MB page
// is touched whole, the padding rows too).
#pragma once

#include <cstddef>
#include <memory>

struct AVCodecContext;

namespace dltsync {

class FramePool {
 public:
  static constexpr size_t kSlabBytes = size_t{32} << 20;

  FramePool();
  ~FramePool();
  FramePool(const FramePool&) = delete;
  FramePool& operator=(const FramePool&) = delete;

  // Gives codec's frames their buffers from this pool: call before
  // avcodec_open2; the pool must outlive codec.
  void Attach(AVCodecContext* codec);
  // Slabs mapped so far, and planes given out of them (not counting those
  // reused from FFmpeg's pools), for the tests.
  size_t slabs_mapped() const;
  size_t planes_carved() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dltsync
