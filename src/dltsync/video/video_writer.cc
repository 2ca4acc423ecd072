#include "dltsync/video/video_writer.h"

#include "dltsync/video/av_error.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
}

#include <cstring>

namespace dltsync {

using internal::AvError;
using internal::AvErrorWithLog;
using internal::LastAvLogError;
using internal::QuietAvLog;

bool VideoWriterOptions::IsValid(std::string* error) const {
  if (width <= 0 || height <= 0 || width % 2 || height % 2) {
    *error = "video size must be positive and even";
    return false;
  }
  if (fps_num <= 0 || fps_den <= 0) {
    *error = "frame rate must be positive";
    return false;
  }
  if (crf < 0 || crf > 51) {
    *error = "crf must be in 0..51";
    return false;
  }
  return true;
}

struct VideoWriter::Impl {
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  int64_t next_pts = 0;
  bool header_written = false;
  std::string path;

  bool Drain(bool flushing, std::string* error) {
    for (;;) {
      const int r = avcodec_receive_packet(codec, packet);
      if (r == AVERROR(EAGAIN) || (flushing && r == AVERROR_EOF)) return true;
      if (r < 0) {
        *error = path + ": encoding failed (" + AvErrorWithLog(r) + ")";
        return false;
      }
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      const int w = av_interleaved_write_frame(format, packet);
      if (w < 0) {
        *error = path + ": cannot write (" + AvErrorWithLog(w) + ")";
        return false;
      }
    }
  }

  void Free() {
    if (frame) av_frame_free(&frame);
    if (packet) av_packet_free(&packet);
    if (codec) avcodec_free_context(&codec);
    if (format) {
      if (format->pb) avio_closep(&format->pb);
      avformat_free_context(format);
      format = nullptr;
    }
  }
};

VideoWriter::VideoWriter() : impl_(std::make_unique<Impl>()) {}
VideoWriter::~VideoWriter() {
  std::string ignored;
  Close(&ignored);
}

bool VideoWriter::Open(const std::string& path, const VideoWriterOptions& o, std::string* error) {
  if (!o.IsValid(error)) return false;
  QuietAvLog();  // the encoders' statistics are not for users; errors come back in messages
  Impl& m = *impl_;
  m.path = path;
  const bool h264 = o.codec == VideoWriterOptions::Codec::kH264;
  const AVCodec* encoder = avcodec_find_encoder_by_name(h264 ? "libx264" : "ffv1");
  if (!encoder) {
    *error = std::string("this FFmpeg has no ") + (h264 ? "libx264" : "ffv1") + " encoder";
    return false;
  }
  int r = avformat_alloc_output_context2(&m.format, nullptr, h264 ? "mp4" : "matroska", path.c_str());
  if (r < 0 || !m.format) {
    *error = path + ": cannot create the container (" + AvErrorWithLog(r) + ")";
    return false;
  }
  m.stream = avformat_new_stream(m.format, nullptr);
  m.codec = avcodec_alloc_context3(encoder);
  m.codec->width = o.width;
  m.codec->height = o.height;
  m.codec->time_base = AVRational{o.fps_den, o.fps_num};
  m.codec->framerate = AVRational{o.fps_num, o.fps_den};
  m.codec->pix_fmt = h264 ? AV_PIX_FMT_YUV420P : AV_PIX_FMT_GRAY8;
  m.codec->thread_count = o.threads;
  m.codec->gop_size = 50;
  if (o.scan != VideoWriterOptions::Scan::kProgressive) {
    m.codec->flags |= AV_CODEC_FLAG_INTERLACED_DCT | AV_CODEC_FLAG_INTERLACED_ME;
    m.codec->field_order = o.scan == VideoWriterOptions::Scan::kTopFieldFirst ? AV_FIELD_TT : AV_FIELD_BB;
  }
  if (m.format->oformat->flags & AVFMT_GLOBALHEADER) m.codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  AVDictionary* opts = nullptr;
  if (h264) {
    av_dict_set(&opts, "crf", std::to_string(o.crf).c_str(), 0);
    av_dict_set(&opts, "preset", "fast", 0);
    if (o.scan != VideoWriterOptions::Scan::kProgressive)
      av_dict_set(&opts, "x264-params",
                  o.scan == VideoWriterOptions::Scan::kTopFieldFirst ? "interlaced=1:tff=1" : "interlaced=1:bff=1", 0);
  } else {
    av_dict_set(&opts, "level", "3", 0);
    av_dict_set(&opts, "slicecrc", "1", 0);
  }
  r = avcodec_open2(m.codec, encoder, &opts);
  av_dict_free(&opts);
  if (r < 0) {
    *error = path + ": cannot open the encoder (" + AvErrorWithLog(r) + ")";
    return false;
  }
  avcodec_parameters_from_context(m.stream->codecpar, m.codec);
  m.stream->time_base = m.codec->time_base;
  m.stream->avg_frame_rate = m.codec->framerate;
  if (o.scan != VideoWriterOptions::Scan::kProgressive) m.stream->codecpar->field_order = m.codec->field_order;
  r = avio_open(&m.format->pb, path.c_str(), AVIO_FLAG_WRITE);
  if (r < 0) {
    *error = path + ": cannot open for writing (" + AvErrorWithLog(r) + ")";
    return false;
  }
  r = avformat_write_header(m.format, nullptr);
  if (r < 0) {
    *error = path + ": cannot write the header (" + AvErrorWithLog(r) + ")";
    return false;
  }
  m.header_written = true;
  m.frame = av_frame_alloc();
  m.frame->format = m.codec->pix_fmt;
  m.frame->width = o.width;
  m.frame->height = o.height;
  av_frame_get_buffer(m.frame, 0);
  if (o.scan != VideoWriterOptions::Scan::kProgressive) {
    m.frame->interlaced_frame = 1;
    m.frame->top_field_first = o.scan == VideoWriterOptions::Scan::kTopFieldFirst;
  }
  m.packet = av_packet_alloc();
  return true;
}

bool VideoWriter::Write(const GrayView& image, std::string* error, long long pts) {
  Impl& m = *impl_;
  if (!m.codec || image.width != m.codec->width || image.height != m.codec->height) {
    *error = m.path + ": frame size does not match the video";
    return false;
  }
  const int r0 = av_frame_make_writable(m.frame);
  if (r0 < 0) {
    *error = m.path + ": " + AvErrorWithLog(r0);
    return false;
  }
  for (int y = 0; y < image.height; ++y)
    std::memcpy(m.frame->data[0] + static_cast<long>(y) * m.frame->linesize[0],
                image.data + static_cast<long>(y) * image.stride_bytes, image.width);
  if (m.codec->pix_fmt == AV_PIX_FMT_YUV420P)
    for (int p = 1; p < 3; ++p)
      for (int y = 0; y < image.height / 2; ++y)
        std::memset(m.frame->data[p] + static_cast<long>(y) * m.frame->linesize[p], 128, image.width / 2);
  if (pts >= 0) m.next_pts = pts;
  m.frame->pts = m.next_pts++;
  const int r = avcodec_send_frame(m.codec, m.frame);
  if (r < 0) {
    *error = m.path + ": encoding failed (" + AvErrorWithLog(r) + ")";
    return false;
  }
  return m.Drain(false, error);
}

bool VideoWriter::Close(std::string* error) {
  Impl& m = *impl_;
  bool ok = true;
  if (m.codec && m.header_written) {
    avcodec_send_frame(m.codec, nullptr);
    ok = m.Drain(true, error);
    const int r = av_write_trailer(m.format);
    if (r < 0 && ok) {
      *error = m.path + ": cannot write the trailer (" + AvErrorWithLog(r) + ")";
      ok = false;
    }
    m.header_written = false;
  }
  m.Free();
  return ok;
}

}  // namespace dltsync
