#include "dltsync/video/frame_pool.h"

#include <sys/mman.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <new>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/buffer.h>
#include <libavutil/imgutils.h>
#include <libavutil/pixdesc.h>
}

namespace dltsync {
namespace {

// FFmpeg's padding after each plane (16 + STRIDE_ALIGN - 1, its largest
// SIMD alignment 64) and its buffers' alignment (av_malloc's, 64).
constexpr size_t kPlanePadding = 16 + 64 - 1;
constexpr size_t kAlignment = 64;
constexpr size_t kHugePage = size_t{2} << 20;

// A mapping that planes are carved from, one after another. It is held by
// each plane carved from it and, while planes may still be carved from it,
// by the pool: the last to let go unmaps it.
struct Slab {
  uint8_t* base = nullptr;
  size_t bytes = 0, used = 0;
  std::atomic<long> holders{1};
};

void Release(Slab* slab) {
  if (--slab->holders == 0) {
    munmap(slab->base, slab->bytes);
    delete slab;
  }
}

// A mapping of at least `bytes`, advised as huge pages; nullptr if none.
Slab* MapSlab(size_t bytes) {
  bytes = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* base = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (base == MAP_FAILED) return nullptr;
  madvise(base, bytes, MADV_HUGEPAGE);  // a hint: where it fails, 4 KB pages
  Slab* slab = new Slab;
  slab->base = static_cast<uint8_t*>(base);
  slab->bytes = bytes;
  return slab;
}

void FreeCarved(void* slab, uint8_t*) { Release(static_cast<Slab*>(slab)); }

}  // namespace

struct FramePool::Impl {
  // Held while a frame gets its buffers (the decoder's threads may ask at
  // once); the planes' pools carve only from within that (av_buffer_pool_get).
  std::mutex mutex;
  Slab* current = nullptr;
  size_t slabs = 0, carved = 0;
  // The layout of the frames given now, and a pool a plane for it.
  int format = -1, width = 0, height = 0;
  int linesize[4] = {0, 0, 0, 0};
  AVBufferPool* pools[4] = {nullptr, nullptr, nullptr, nullptr};

  ~Impl() {
    ClosePools();
    if (current) Release(current);
  }
  void ClosePools() {
    // Each pool is freed once its buffers held elsewhere are back.
    for (AVBufferPool*& p : pools) av_buffer_pool_uninit(&p);
  }

  AVBufferRef* Carve(size_t size) {
    size = (size + kAlignment - 1) / kAlignment * kAlignment;
    if (!current || current->used + size > current->bytes) {
      Slab* next = MapSlab(std::max(size, kSlabBytes));
      if (!next) return nullptr;
      if (current) Release(current);
      current = next;
      ++slabs;
    }
    uint8_t* plane = current->base + current->used;
    ++current->holders;
    AVBufferRef* ref = av_buffer_create(plane, size, FreeCarved, current, 0);
    if (!ref) {
      --current->holders;
      return nullptr;
    }
    current->used += size;
    ++carved;
    return ref;
  }
  static AVBufferRef* CarveFor(void* impl, size_t size) { return static_cast<Impl*>(impl)->Carve(size); }

  // Whether the layout describes frames like f, from codec.
  static bool Describes(const AVCodecContext* codec, const AVFrame* f) {
    if (!(codec->codec->capabilities & AV_CODEC_CAP_DR1) || codec->hw_frames_ctx) return false;
    const AVPixFmtDescriptor* d = av_pix_fmt_desc_get(static_cast<AVPixelFormat>(f->format));
    constexpr uint64_t kNotPlanes = AV_PIX_FMT_FLAG_PAL | AV_PIX_FMT_FLAG_HWACCEL | AV_PIX_FMT_FLAG_BITSTREAM;
    return d && !(d->flags & kNotPlanes) && f->width > 0 && f->height > 0;
  }

  // The pools for frames like f (as FFmpeg's default's update_frame_pool
  // lays them out); false where the layout cannot be had.
  bool PoolsFor(AVCodecContext* codec, const AVFrame* f) {
    if (pools[0] && f->format == format && f->width == width && f->height == height) return true;
    ClosePools();
    const auto pixels = static_cast<AVPixelFormat>(f->format);
    int w = f->width, h = f->height;
    int align[AV_NUM_DATA_POINTERS];
    avcodec_align_dimensions2(codec, &w, &h, align);
    int lines[4];
    for (bool unaligned = true; unaligned;) {
      if (av_image_fill_linesizes(lines, pixels, w) < 0) return false;
      w += w & ~(w - 1);  // the next try: its lowest bit doubled
      unaligned = false;
      for (int i = 0; i < 4; ++i) unaligned |= align[i] > 0 && lines[i] % align[i] != 0;
    }
    const ptrdiff_t strides[4] = {lines[0], lines[1], lines[2], lines[3]};
    size_t sizes[4];
    if (av_image_fill_plane_sizes(sizes, pixels, h, strides) < 0) return false;
    for (int i = 0; i < 4 && sizes[i] > 0; ++i) {
      linesize[i] = lines[i];
      pools[i] = av_buffer_pool_init2(sizes[i] + kPlanePadding, this, CarveFor, nullptr);
      if (!pools[i]) return false;
    }
    format = f->format, width = f->width, height = f->height;
    return true;
  }

  static int GetBuffer(AVCodecContext* codec, AVFrame* f, int flags) {
    Impl* m = static_cast<Impl*>(codec->opaque);
    if (!Describes(codec, f)) return avcodec_default_get_buffer2(codec, f, flags);
    std::lock_guard<std::mutex> lock(m->mutex);
    if (!m->PoolsFor(codec, f)) {
      m->ClosePools();
      return avcodec_default_get_buffer2(codec, f, flags);
    }
    for (int i = 0; i < AV_NUM_DATA_POINTERS; ++i) f->data[i] = nullptr, f->linesize[i] = 0;
    for (int i = 0; i < 4 && m->pools[i]; ++i) {
      f->buf[i] = av_buffer_pool_get(m->pools[i]);
      if (!f->buf[i]) {
        av_frame_unref(f);
        return AVERROR(ENOMEM);
      }
      f->data[i] = f->buf[i]->data;
      f->linesize[i] = m->linesize[i];
    }
    f->extended_data = f->data;
    return 0;
  }
};

FramePool::FramePool() : impl_(std::make_unique<Impl>()) {}
FramePool::~FramePool() = default;

void FramePool::Attach(AVCodecContext* codec) {
  codec->opaque = impl_.get();
  codec->get_buffer2 = Impl::GetBuffer;
}

size_t FramePool::slabs_mapped() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->slabs;
}

size_t FramePool::planes_carved() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->carved;
}

}  // namespace dltsync
