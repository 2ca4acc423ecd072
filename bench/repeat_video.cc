// Makes a long recording from a short one without re-encoding: the clip's
// packets copied N times, each copy's timestamps moved on by the clip's
// duration, so the result is one continuous stream (the clip must begin with
// a key frame, as the renderer's do). For the long-recording benchmark.
// Run: build/bench/repeat_video CLIP.mp4 TIMES OUT.mp4
extern "C" {
#include <libavformat/avformat.h>
}

#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: repeat_video CLIP TIMES OUT\n");
    return 2;
  }
  const int times = std::atoi(argv[2]);
  AVFormatContext* in = nullptr;
  if (avformat_open_input(&in, argv[1], nullptr, nullptr) < 0 || avformat_find_stream_info(in, nullptr) < 0) {
    std::fprintf(stderr, "%s: cannot read\n", argv[1]);
    return 1;
  }
  const int video = av_find_best_stream(in, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (video < 0 || times < 1) return 1;
  AVStream* in_stream = in->streams[video];
  AVFormatContext* out = nullptr;
  avformat_alloc_output_context2(&out, nullptr, nullptr, argv[3]);
  AVStream* out_stream = avformat_new_stream(out, nullptr);
  avcodec_parameters_copy(out_stream->codecpar, in_stream->codecpar);
  out_stream->codecpar->codec_tag = 0;
  out_stream->time_base = in_stream->time_base;
  out_stream->avg_frame_rate = in_stream->avg_frame_rate;
  if (avio_open(&out->pb, argv[3], AVIO_FLAG_WRITE) < 0 || avformat_write_header(out, nullptr) < 0) {
    std::fprintf(stderr, "%s: cannot write\n", argv[3]);
    return 1;
  }
  // One pass to learn the clip's length in stream ticks (last pts + one frame).
  AVPacket* packet = av_packet_alloc();
  int64_t first = AV_NOPTS_VALUE, last = 0, step = 0;
  while (av_read_frame(in, packet) >= 0) {
    if (packet->stream_index == video && packet->pts != AV_NOPTS_VALUE) {
      if (first == AV_NOPTS_VALUE || packet->pts < first) first = packet->pts;
      if (packet->pts > last) last = packet->pts;
      if (packet->duration > 0) step = packet->duration;
    }
    av_packet_unref(packet);
  }
  if (step <= 0) step = av_rescale_q(1, av_inv_q(in_stream->avg_frame_rate), in_stream->time_base);
  const int64_t length = last - first + step;
  for (int k = 0; k < times; ++k) {
    av_seek_frame(in, video, 0, AVSEEK_FLAG_BACKWARD);
    while (av_read_frame(in, packet) >= 0) {
      if (packet->stream_index != video) {
        av_packet_unref(packet);
        continue;
      }
      if (packet->pts != AV_NOPTS_VALUE) packet->pts += k * length;
      if (packet->dts != AV_NOPTS_VALUE) packet->dts += k * length;
      packet->stream_index = 0;
      av_packet_rescale_ts(packet, in_stream->time_base, out_stream->time_base);
      if (av_interleaved_write_frame(out, packet) < 0) return 1;
    }
  }
  av_write_trailer(out);
  avio_closep(&out->pb);
  avformat_free_context(out);
  avformat_close_input(&in);
  av_packet_free(&packet);
  return 0;
}
