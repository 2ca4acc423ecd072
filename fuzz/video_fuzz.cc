// Fuzzes the demux/decode entry point on arbitrary bytes: open, then decode
// (fields split when flagged) up to 30 frames, as detect would.
#include "dltsync/video/video_reader.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = dltsync::fuzz::WriteInput(data, size, ".bin");
  dltsync::VideoReader reader;
  std::string error;
  if (!reader.Open(path, {}, &error)) return 0;
  dltsync::DecodedFrame frame;
  long sum = 0;
  for (int i = 0; i < 30 && reader.Next(&frame); ++i)
    sum += frame.gray.view.width > 0 ? frame.gray.view.at(frame.gray.view.width - 1, frame.gray.view.height - 1) : 0;
  return sum < 0;
}
