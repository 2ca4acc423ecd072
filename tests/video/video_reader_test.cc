// Decoding reports what breaks naive timing: frames dropped (timestamp gaps)
// and variable frame rates, while every frame keeps its true time.
#include "dltsync/video/video_reader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "dltsync/video/decode_ahead.h"
#include "dltsync/video/video_writer.h"

namespace dltsync {
namespace {

namespace fs = std::filesystem;

std::string WriteWithPts(const fs::path& path, const std::vector<long long>& pts) {
  VideoWriterOptions o;
  o.width = 64;
  o.height = 48;
  o.fps_num = 50;
  VideoWriter w;
  std::string error;
  EXPECT_TRUE(w.Open(path.string(), o, &error)) << error;
  GrayImage image(64, 48, 100);
  for (size_t k = 0; k < pts.size(); ++k) {
    image.pixels[k % image.pixels.size()] = 250;  // not all frames alike
    EXPECT_TRUE(w.Write(image.view(), &error, pts[k])) << error;
  }
  EXPECT_TRUE(w.Close(&error)) << error;
  return path.string();
}

TEST(VideoReader, DroppedFramesAreReportedAndTimesStayTrue) {
  const fs::path dir = fs::temp_directory_path() / "dltsync_reader_test";
  fs::create_directories(dir);
  const std::vector<long long> pts = {0, 1, 2, 4, 5, 6, 9, 10, 11, 12};  // frames 3, 7, 8 dropped
  const std::string path = WriteWithPts(dir / "drops.mp4", pts);
  VideoReader reader;
  std::string error;
  ASSERT_TRUE(reader.Open(path, {}, &error)) << error;
  DecodedFrame f;
  std::vector<double> times;
  while (reader.Next(&f)) times.push_back(f.time_s);
  ASSERT_EQ(times.size(), pts.size());
  for (size_t k = 0; k < pts.size(); ++k) EXPECT_NEAR(times[k], pts[k] / 50.0, 1e-6) << k;
  EXPECT_EQ(reader.stats().timestamp_gaps, 2);
  EXPECT_TRUE(reader.stats().variable_frame_rate);
  // --fps overrides the timestamps (for broken containers): index / fps.
  VideoReaderOptions fixed;
  fixed.fps_override = 25.0;
  VideoReader r2;
  ASSERT_TRUE(r2.Open(path, fixed, &error)) << error;
  int k = 0;
  while (r2.Next(&f)) EXPECT_NEAR(f.time_s, k++ / 25.0, 1e-9);
  fs::remove_all(dir);
}

TEST(VideoReader, SteadyVideoIsNotVariable) {
  const fs::path dir = fs::temp_directory_path() / "dltsync_reader_steady";
  fs::create_directories(dir);
  const std::string path = WriteWithPts(dir / "steady.mp4", {0, 1, 2, 3, 4, 5, 6, 7});
  VideoReader reader;
  std::string error;
  ASSERT_TRUE(reader.Open(path, {}, &error)) << error;
  DecodedFrame f;
  while (reader.Next(&f)) {
  }
  EXPECT_EQ(reader.stats().frames, 8);
  EXPECT_EQ(reader.stats().timestamp_gaps, 0);
  EXPECT_FALSE(reader.stats().variable_frame_rate);
  EXPECT_NEAR(reader.stats().nominal_fps, 50.0, 1e-6);
  fs::remove_all(dir);
}

// A frame holds the decoder's buffer (DecodedFrame::gray.owner), not a
// copy: frames kept past the end of the stream, and past the reader, still
// hold what they held when decoded, although the decoder went on into
// other buffers (40 frames, each unlike the one before).
TEST(VideoReader, FramesHeldStayAsDecodedAsTheDecodingGoesOn) {
  const fs::path dir = fs::temp_directory_path() / "dltsync_reader_held";
  fs::create_directories(dir);
  std::vector<long long> pts;
  for (long long k = 0; k < 40; ++k) pts.push_back(k);
  const std::string path = WriteWithPts(dir / "held.mp4", pts);
  std::string error;
  std::vector<std::vector<std::uint8_t>> as_decoded;
  std::vector<DecodedFrame> held;
  {
    VideoReader reader;
    ASSERT_TRUE(reader.Open(path, {}, &error)) << error;
    DecodedFrame f;
    while (reader.Next(&f)) {
      ASSERT_NE(f.gray.owner, nullptr);
      GrayImage copy;
      copy.Assign(f.gray.view);
      as_decoded.push_back(copy.pixels);
      held.push_back(f);
    }
  }
  ASSERT_EQ(held.size(), pts.size());
  for (size_t k = 0; k < held.size(); ++k) {
    GrayImage now;
    now.Assign(held[k].gray.view);
    EXPECT_EQ(now.pixels, as_decoded[k]) << "frame " << k;
    if (k > 0) {
      EXPECT_NE(as_decoded[k], as_decoded[k - 1]) << "frame " << k;
    }
  }
  fs::remove_all(dir);
}

// Decoding ahead on a thread of its own gives the same frames, times and
// pixels in the same order, then the reader's stats; stopped early (a
// failing sink), it ends without waiting for the rest.
TEST(DecodeAhead, GivesWhatTheReaderGivesInOrder) {
  const fs::path dir = fs::temp_directory_path() / "dltsync_decode_ahead";
  fs::create_directories(dir);
  std::vector<long long> pts;
  for (long long k = 0; k < 40; ++k) pts.push_back(k == 20 ? 22 : k < 20 ? k : k + 2);  // a gap after frame 19
  const std::string path = WriteWithPts(dir / "ahead.mp4", pts);
  std::string error;
  VideoReader direct;
  ASSERT_TRUE(direct.Open(path, {}, &error)) << error;
  std::vector<std::pair<double, std::vector<std::uint8_t>>> want;
  DecodedFrame f;
  while (direct.Next(&f)) {
    GrayImage copy;
    copy.Assign(f.gray.view);
    want.push_back({f.time_s, copy.pixels});
  }
  ASSERT_EQ(want.size(), pts.size());
  VideoReader reader;
  ASSERT_TRUE(reader.Open(path, {}, &error)) << error;
  {
    DecodeAhead ahead(&reader, 4);
    size_t k = 0;
    while (ahead.Next(&f)) {
      ASSERT_LT(k, want.size());
      EXPECT_EQ(f.index, static_cast<int>(k));
      EXPECT_EQ(f.time_s, want[k].first);
      GrayImage copy;
      copy.Assign(f.gray.view);
      EXPECT_EQ(copy.pixels, want[k].second) << "frame " << k;
      ++k;
    }
    EXPECT_EQ(k, want.size());
    EXPECT_FALSE(ahead.Next(&f)) << "and stays at the end";
  }
  EXPECT_EQ(reader.stats().frames, direct.stats().frames);
  EXPECT_EQ(reader.stats().timestamp_gaps, 1);
  VideoReader stopped;
  ASSERT_TRUE(stopped.Open(path, {}, &error)) << error;
  {
    DecodeAhead ahead(&stopped, 1);
    ASSERT_TRUE(ahead.Next(&f));
  }  // destroyed with frames still to decode
  fs::remove_all(dir);
}

TEST(VideoReader, NotAVideoIsAClearError) {
  const fs::path p = fs::temp_directory_path() / "dltsync_not_video.txt";
  std::ofstream(p) << "hello";
  VideoReader reader;
  std::string error;
  EXPECT_FALSE(reader.Open(p.string(), {}, &error));
  EXPECT_NE(error.find(p.string()), std::string::npos) << error;
  EXPECT_FALSE(reader.Open("/no/such/file.mp4", {}, &error));
  fs::remove(p);
}

}  // namespace
}  // namespace dltsync
