// The baseline of the end-to-end benchmarks: bare FFmpeg decoding of each
// file given, in turn, through libavformat and libavcodec alone (the
// decoder's own threading, every frame decoded and dropped, no conversion),
// as `ffmpeg -i FILE -f null -` would. Prints the frames decoded.
// Run: build/bench/decode_only FILE...
extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
}

#include <cstdio>

namespace {

// Frames decoded from path, or -1.
long DecodeFile(const char* path) {
  AVFormatContext* format = nullptr;
  if (avformat_open_input(&format, path, nullptr, nullptr) < 0) return -1;
  long frames = -1;
  AVCodecContext* codec = nullptr;
  AVPacket* packet = av_packet_alloc();
  AVFrame* frame = av_frame_alloc();
  const AVCodec* decoder = nullptr;
  const int stream = avformat_find_stream_info(format, nullptr) < 0
                         ? -1
                         : av_find_best_stream(format, AVMEDIA_TYPE_VIDEO, -1, -1, &decoder, 0);
  if (stream >= 0 && (codec = avcodec_alloc_context3(decoder)) != nullptr &&
      avcodec_parameters_to_context(codec, format->streams[stream]->codecpar) >= 0 &&
      avcodec_open2(codec, decoder, nullptr) >= 0) {
    frames = 0;
    const auto drain = [&] {
      while (avcodec_receive_frame(codec, frame) >= 0) ++frames, av_frame_unref(frame);
    };
    while (av_read_frame(format, packet) >= 0) {
      if (packet->stream_index == stream && avcodec_send_packet(codec, packet) >= 0) drain();
      av_packet_unref(packet);
    }
    avcodec_send_packet(codec, nullptr);
    drain();
  }
  av_frame_free(&frame);
  av_packet_free(&packet);
  avcodec_free_context(&codec);
  avformat_close_input(&format);
  return frames;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: decode_only FILE...\n");
    return 2;
  }
  long total = 0;
  for (int i = 1; i < argc; ++i) {
    const long frames = DecodeFile(argv[i]);
    if (frames < 0) {
      std::fprintf(stderr, "%s: cannot decode\n", argv[i]);
      return 1;
    }
    total += frames;
  }
  std::printf("%ld\n", total);
  return 0;
}
