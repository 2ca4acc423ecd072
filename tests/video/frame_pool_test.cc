// The decoder's frames from FramePool are laid out as FFmpeg's default
// gives them (the same linesizes) and decode to the same bytes, 40 of them
// held at once (carved from a few slabs, not allocated one by one), and stay
// readable after the decoder and the pool are gone.
#include "dltsync/video/frame_pool.h"

#include <gtest/gtest.h>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
}

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace dltsync {
namespace {

using Frames = std::vector<std::shared_ptr<AVFrame>>;

// The first `count` frames of path's video, every one held; the decoder
// takes its buffers from *pool where given.
Frames Decode(const std::string& path, size_t count, FramePool* pool) {
  Frames frames;
  AVFormatContext* format = nullptr;
  if (avformat_open_input(&format, path.c_str(), nullptr, nullptr) < 0) return frames;
  const AVCodec* decoder = nullptr;
  const int stream = avformat_find_stream_info(format, nullptr) < 0
                         ? -1
                         : av_find_best_stream(format, AVMEDIA_TYPE_VIDEO, -1, -1, &decoder, 0);
  AVCodecContext* codec = stream >= 0 ? avcodec_alloc_context3(decoder) : nullptr;
  if (codec && avcodec_parameters_to_context(codec, format->streams[stream]->codecpar) >= 0) {
    codec->thread_count = 1;
    if (pool) pool->Attach(codec);
    AVPacket* packet = av_packet_alloc();
    if (avcodec_open2(codec, decoder, nullptr) >= 0)
      while (frames.size() < count && av_read_frame(format, packet) >= 0) {
        if (packet->stream_index == stream && avcodec_send_packet(codec, packet) >= 0)
          for (;;) {
            std::shared_ptr<AVFrame> f(av_frame_alloc(), [](AVFrame* x) { av_frame_free(&x); });
            if (avcodec_receive_frame(codec, f.get()) < 0) break;
            frames.push_back(f);
          }
        av_packet_unref(packet);
      }
    av_packet_free(&packet);
  }
  avcodec_free_context(&codec);
  avformat_close_input(&format);
  return frames;
}

TEST(FramePool, DecodesTheSameFramesAsFFmpegsOwnBuffersAndOutlivesTheDecoder) {
  const std::string path = std::string(DLTSYNC_TEST_DATA_DIR) + "/../../sample_videos/giant_circles/cam1.mp4";
  constexpr size_t kFrames = 40;
  const Frames reference = Decode(path, kFrames, nullptr);
  ASSERT_EQ(reference.size(), kFrames);
  Frames pooled;
  size_t slabs = 0, carved = 0;
  {
    FramePool pool;
    pooled = Decode(path, kFrames, &pool);
    slabs = pool.slabs_mapped();
    carved = pool.planes_carved();
  }  // the pool goes; the frames held keep their slabs
  ASSERT_EQ(pooled.size(), kFrames);
  const AVFrame& first = *pooled.front();
  const size_t frame_bytes = static_cast<size_t>(first.linesize[0]) * first.height * 3 / 2;
  EXPECT_GE(carved, 3 * kFrames) << "every plane of every frame held";
  EXPECT_GE(slabs, 1u);
  EXPECT_LE(slabs, (kFrames + 8) * frame_bytes / FramePool::kSlabBytes + 2) << "planes carved side by side";
  for (size_t k = 0; k < kFrames; ++k) {
    const AVFrame& a = *reference[k];
    const AVFrame& b = *pooled[k];
    ASSERT_EQ(b.format, a.format);
    ASSERT_EQ(b.width, a.width);
    ASSERT_EQ(b.height, a.height);
    for (int plane = 0; plane < 3; ++plane) {
      SCOPED_TRACE("frame " + std::to_string(k) + ", plane " + std::to_string(plane));
      EXPECT_EQ(b.linesize[plane], a.linesize[plane]);
      EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b.data[plane]) % 64, 0u);
      const int rows = plane == 0 ? a.height : (a.height + 1) / 2;
      const int bytes = plane == 0 ? a.width : (a.width + 1) / 2;
      for (int r = 0; r < rows; ++r)
        ASSERT_EQ(std::memcmp(a.data[plane] + static_cast<long>(r) * a.linesize[plane],
                              b.data[plane] + static_cast<long>(r) * b.linesize[plane], bytes),
                  0)
            << "row " << r;
    }
  }
}

}  // namespace
}  // namespace dltsync
