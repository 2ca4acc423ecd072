#include "dltsync/video/video_reader.h"

#include "dltsync/video/av_error.h"
#include "dltsync/video/frame_pool.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/display.h>
#include <libavutil/imgutils.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <new>
#include <vector>

namespace dltsync {

using internal::AvError;
using internal::AvErrorWithLog;
using internal::LastAvLogError;
using internal::QuietAvLog;
namespace {
// Pixel formats whose first plane is 8-bit luma, usable as gray directly.
bool HasLumaPlane(int format) {
  switch (format) {
    case AV_PIX_FMT_GRAY8:
    case AV_PIX_FMT_YUV420P:
    case AV_PIX_FMT_YUVJ420P:
    case AV_PIX_FMT_YUV422P:
    case AV_PIX_FMT_YUVJ422P:
    case AV_PIX_FMT_YUV444P:
    case AV_PIX_FMT_YUVJ444P:
    case AV_PIX_FMT_YUV440P:
    case AV_PIX_FMT_YUV411P:
    case AV_PIX_FMT_NV12:
    case AV_PIX_FMT_NV21:
      return true;
    default:
      return false;
  }
}
}  // namespace

struct VideoReader::Impl {
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  FramePool frame_pool;  // codec's frames' buffers (outlives codec: freed in ~Impl's body)
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* sws = nullptr;
  int stream_index = -1;
  AVRational time_base{1, 1};
  VideoReaderOptions options;
  DecodeStats stats;
  std::string error, path;
  bool eof_sent = false, finished = false;
  int64_t first_pts = AV_NOPTS_VALUE, last_pts = AV_NOPTS_VALUE;
  int out_index = 0;
  std::vector<double> steps_s;
  // A decoded frame split into fields: the second one is still to be given.
  bool pending_second_field = false;
  DecodedFrame second_field;

  ~Impl() {
    if (sws) sws_freeContext(sws);
    if (frame) av_frame_free(&frame);
    if (packet) av_packet_free(&packet);
    if (codec) avcodec_free_context(&codec);
    if (format) avformat_close_input(&format);
  }

  // The next decoded AVFrame; false at the end or on error.
  bool Decode() {
    for (;;) {
      const int r = avcodec_receive_frame(codec, frame);
      if (r == 0) return true;
      if (r == AVERROR_EOF) return false;
      if (r != AVERROR(EAGAIN)) {
        error =
            path + ": decoding failed after " + std::to_string(stats.frames) + " frames (" + AvErrorWithLog(r) + ")";
        stats.truncated = true;
        return false;
      }
      if (eof_sent) return false;
      const int rr = av_read_frame(format, packet);
      if (rr < 0) {
        if (rr != AVERROR_EOF) stats.truncated = true;
        avcodec_send_packet(codec, nullptr);
        eof_sent = true;
        continue;
      }
      if (packet->stream_index == stream_index) {
        const int s = avcodec_send_packet(codec, packet);
        if (s < 0 && s != AVERROR(EAGAIN) && s != AVERROR_INVALIDDATA) {
          error = path + ": decoding failed (" + AvErrorWithLog(s) + ")";
          stats.truncated = true;
          av_packet_unref(packet);
          return false;
        }
        if (s == AVERROR_INVALIDDATA) stats.truncated = true;
      }
      av_packet_unref(packet);
    }
  }

  // The frame's gray, sharing the ownership of its pixels: a new reference
  // to the buffer of the decoder's luma plane (the decoder writes into
  // other buffers while it lives), or to the whole frame where that plane
  // has no buffer of its own, or a conversion of its own.
  SharedGray Gray() {
    if (HasLumaPlane(frame->format)) {
      // The chroma planes' buffers (FFmpeg's default: a pool a plane) go
      // back to the decoder at once: held, they grew its pools by the frames
      // held ahead and by the tracker. On the gym-like 720p clip the decoder
      // allocated 81 buffers against 129 (2.7 thousand fewer page faults),
      // and detect took 0.722-0.729 s against 0.739-0.750 s.
      const AVBufferRef* b = frame->buf[0];
      if (b && frame->linesize[0] > 0 && frame->data[0] >= b->data &&
          frame->data[0] - b->data + static_cast<long>(frame->linesize[0]) * (frame->height - 1) + frame->width <=
              static_cast<long>(b->size)) {
        const std::shared_ptr<AVBufferRef> kept(av_buffer_ref(b), [](AVBufferRef* r) { av_buffer_unref(&r); });
        if (!kept) throw std::bad_alloc();
        return {{frame->width, frame->height, frame->linesize[0], frame->data[0]}, kept};
      }
      const std::shared_ptr<AVFrame> kept(av_frame_clone(frame), [](AVFrame* f) { av_frame_free(&f); });
      if (!kept) throw std::bad_alloc();
      return {{kept->width, kept->height, kept->linesize[0], kept->data[0]}, kept};
    }
    sws = sws_getCachedContext(sws, frame->width, frame->height, static_cast<AVPixelFormat>(frame->format),
                               frame->width, frame->height, AV_PIX_FMT_GRAY8, SWS_BILINEAR, nullptr, nullptr, nullptr);
    const auto converted = std::make_shared<GrayImage>(frame->width, frame->height);
    uint8_t* dst[4] = {converted->pixels.data(), nullptr, nullptr, nullptr};
    int dst_stride[4] = {frame->width, 0, 0, 0};
    sws_scale(sws, frame->data, frame->linesize, 0, frame->height, dst, dst_stride);
    return {converted->view(), converted};
  }
};

VideoReader::VideoReader() : impl_(std::make_unique<Impl>()) {}
VideoReader::~VideoReader() = default;
const std::string& VideoReader::error() const { return impl_->error; }
const DecodeStats& VideoReader::stats() const { return impl_->stats; }
int VideoReader::width() const { return impl_->codec ? impl_->codec->width : 0; }
int VideoReader::height() const { return impl_->codec ? impl_->codec->height : 0; }

bool VideoReader::Open(const std::string& path, const VideoReaderOptions& options, std::string* error) {
  Impl& m = *impl_;
  m.path = path;
  m.options = options;
  QuietAvLog();
  LastAvLogError().clear();
  int r = avformat_open_input(&m.format, path.c_str(), nullptr, nullptr);
  if (r < 0) {
    *error = path + ": cannot open as media (" + AvErrorWithLog(r) + ")";
    // An MP4 (an 'ftyp' box first) without its index: the recording was cut.
    char head[8] = {0};
    if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
      if (std::fread(head, 1, sizeof head, f) != sizeof head) head[4] = 0;
      std::fclose(f);
    }
    if (error->find("moov atom not found") != std::string::npos && std::string(head + 4, 4) == "ftyp")
      *error += "; an MP4 without its index was cut short before the camera finished writing it";
    return false;
  }
  r = avformat_find_stream_info(m.format, nullptr);
  if (r < 0) {
    *error = path + ": cannot read stream information (" + AvErrorWithLog(r) + ")";
    return false;
  }
  const AVCodec* decoder = nullptr;
  m.stream_index = av_find_best_stream(m.format, AVMEDIA_TYPE_VIDEO, -1, -1, &decoder, 0);
  if (m.stream_index < 0 || !decoder) {
    *error = path + ": no video stream";
    return false;
  }
  AVStream* stream = m.format->streams[m.stream_index];
  m.time_base = stream->time_base;
  m.codec = avcodec_alloc_context3(decoder);
  avcodec_parameters_to_context(m.codec, stream->codecpar);
  m.codec->thread_count = options.decoder_threads;
  m.frame_pool.Attach(m.codec);
  r = avcodec_open2(m.codec, decoder, nullptr);
  if (r < 0) {
    *error = path + ": cannot open the decoder (" + AvErrorWithLog(r) + ")";
    return false;
  }
  m.stats.codec_name = decoder->name;
  m.stats.container_frames = stream->nb_frames;
  if (stream->duration != AV_NOPTS_VALUE && stream->duration > 0)
    m.stats.container_duration_s = stream->duration * av_q2d(stream->time_base);
  else if (m.format->duration != AV_NOPTS_VALUE && m.format->duration > 0)
    m.stats.container_duration_s = static_cast<double>(m.format->duration) / AV_TIME_BASE;
  if (stream->avg_frame_rate.num > 0 && stream->avg_frame_rate.den > 0)
    m.stats.nominal_fps = av_q2d(stream->avg_frame_rate);
  else if (stream->r_frame_rate.num > 0 && stream->r_frame_rate.den > 0)
    m.stats.nominal_fps = av_q2d(stream->r_frame_rate);
  const uint8_t* matrix = av_stream_get_side_data(stream, AV_PKT_DATA_DISPLAYMATRIX, nullptr);
  if (matrix) m.stats.rotation_deg = -av_display_rotation_get(reinterpret_cast<const int32_t*>(matrix));
  if (!std::isfinite(m.stats.rotation_deg)) m.stats.rotation_deg = 0.0;
  const AVFieldOrder order = stream->codecpar->field_order;
  m.stats.interlaced = order == AV_FIELD_TT || order == AV_FIELD_BB || order == AV_FIELD_TB || order == AV_FIELD_BT;
  m.frame = av_frame_alloc();
  m.packet = av_packet_alloc();
  return true;
}

bool VideoReader::Next(DecodedFrame* out) {
  Impl& m = *impl_;
  if (m.pending_second_field) {
    m.pending_second_field = false;
    *out = m.second_field;
    return true;
  }
  if (m.finished || !m.Decode()) {
    m.finished = true;
    // Steps between frames: report VFR and gaps once the stream has ended.
    if (!m.steps_s.empty()) {
      std::vector<double> s = m.steps_s;
      std::sort(s.begin(), s.end());
      const double median = s[s.size() / 2];
      m.stats.min_step_s = s.front();
      m.stats.max_step_s = s.back();
      m.stats.variable_frame_rate = (s.back() - s.front()) > 0.1 * median;
    }
    const double declared_frames = m.stats.container_duration_s * m.stats.nominal_fps;
    if (declared_frames > 0.0 && m.stats.frames < 0.9 * declared_frames - 2.0) m.stats.truncated = true;
    return false;
  }
  ++m.stats.frames;
  int64_t pts = m.frame->best_effort_timestamp;
  if (pts == AV_NOPTS_VALUE) pts = m.frame->pts;
  double time_s;
  if (m.options.fps_override > 0.0 || pts == AV_NOPTS_VALUE) {
    const double fps = m.options.fps_override > 0.0 ? m.options.fps_override : m.stats.nominal_fps;
    time_s = fps > 0.0 ? (m.stats.frames - 1) / fps : m.stats.frames - 1;
  } else {
    if (m.first_pts == AV_NOPTS_VALUE) m.first_pts = pts;
    if (m.last_pts != AV_NOPTS_VALUE) {
      const double step = (pts - m.last_pts) * av_q2d(m.time_base);
      if (pts == m.last_pts) ++m.stats.repeated_timestamps;
      if (m.stats.nominal_fps > 0.0 && step > 1.5 / m.stats.nominal_fps) ++m.stats.timestamp_gaps;
      if (step > 0.0) m.steps_s.push_back(step);
    }
    m.last_pts = pts;
    time_s = (pts - m.first_pts) * av_q2d(m.time_base);
  }
  const SharedGray gray = m.Gray();
  const bool flagged = m.frame->interlaced_frame || m.stats.interlaced;
  bool split = false, top_first = true;
  switch (m.options.fields) {
    case VideoReaderOptions::Fields::kAuto:
      split = flagged;
      top_first = m.frame->interlaced_frame
                      ? m.frame->top_field_first
                      : m.codec->field_order != AV_FIELD_BB && m.codec->field_order != AV_FIELD_BT;
      break;
    case VideoReaderOptions::Fields::kOff:
      split = false;
      break;
    case VideoReaderOptions::Fields::kTopFirst:
      split = true, top_first = true;
      break;
    case VideoReaderOptions::Fields::kBottomFirst:
      split = true, top_first = false;
      break;
  }
  if (!split) {
    *out = {m.out_index++, time_s, gray, -1};
    return true;
  }
  m.stats.interlaced = true;
  const double frame_s = m.stats.nominal_fps > 0.0 ? 1.0 / m.stats.nominal_fps : 0.0;
  const auto field = [&](int parity) {
    const GrayView& v = gray.view;
    return SharedGray{{v.width, v.height / 2, v.stride_bytes * 2, v.data + parity * v.stride_bytes}, gray.owner};
  };
  const int first = top_first ? 0 : 1;
  *out = {m.out_index++, time_s, field(first), first};
  m.second_field = {m.out_index++, time_s + 0.5 * frame_s, field(1 - first), 1 - first};
  m.pending_second_field = true;
  return true;
}

}  // namespace dltsync
