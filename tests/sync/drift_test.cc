#include "dltsync/sync/drift.h"

#include <gtest/gtest.h>

#include "dltsync/core/camera_source.h"
#include "synthetic_motion.h"

namespace dltsync {
namespace {

std::vector<CameraData> Pair(double rate, const std::vector<Dlt>& dlts) {
  const auto motion = [](int m, double t) { return testing::GiantCircleLandmark(m, t, false); };
  return {testing::SampleCamera("cam1", dlts[0], motion, {.noise_px = 0.3, .seed = 1}),
          testing::SampleCamera("cam2", dlts[1], motion, {.offset_s = 0.0, .rate = rate, .noise_px = 0.3, .seed = 2})};
}

TEST(OffsetsInWindows, GenlockedCamerasAreSteady) {
  const auto dlts = testing::GymCameras(2);
  const auto cams = Pair(1.0, dlts);
  const SyncResult whole = FindOffsets(CamerasInMemory(cams), dlts, {});
  ASSERT_TRUE(whole.ok);
  const DriftReport d = OffsetsInWindows(CamerasInMemory(cams), dlts, whole, {}, 3);
  ASSERT_EQ(d.windows.size(), 3u);
  for (const auto& w : d.windows) {
    ASSERT_TRUE(w.ok) << w.message;
    EXPECT_NEAR(w.cameras[1].offset_s, 0.0, 0.0005);
  }
  EXPECT_FALSE(d.moves) << d.summary;
}

TEST(OffsetsInWindows, ADriftingClockIsSeen) {
  // 1000 ppm fast: over 10 s cam2's offset moves by 10 ms.
  const auto dlts = testing::GymCameras(2);
  const auto cams = Pair(1.0 + 1000e-6, dlts);
  const SyncResult whole = FindOffsets(CamerasInMemory(cams), dlts, {});
  ASSERT_TRUE(whole.ok);
  const DriftReport d = OffsetsInWindows(CamerasInMemory(cams), dlts, whole, {}, 3);
  ASSERT_TRUE(d.windows.front().ok && d.windows.back().ok);
  // Window centres at about 1.7, 5 and 8.3 s: offsets of about 1.7 and 8.3 ms.
  EXPECT_NEAR(d.windows.front().cameras[1].offset_s, 0.0017, 0.0007);
  EXPECT_NEAR(d.windows.back().cameras[1].offset_s, 0.0083, 0.0007);
  EXPECT_TRUE(d.moves) << d.summary;
  EXPECT_NE(d.summary.find("moves"), std::string::npos);
}

// After 5 s the movement slows to 1/100 of its speed: the last window is
// determined but its interval is wider than a frame (here -19 ms, interval
// -33 to -7 ms, the truth 0), and with a camera that keeps its offset it is
// not taken for a move.
TEST(OffsetsInWindows, AWindowThatHardlyPinsTheOffsetIsNotTakenForAMove) {
  const auto dlts = testing::GymCameras(2);
  const auto motion = [](int m, double t) {
    constexpr double kSlowFrom = 5.0;
    return testing::GiantCircleLandmark(m, t < kSlowFrom ? t : kSlowFrom + 0.01 * (t - kSlowFrom), false);
  };
  const std::vector<CameraData> cams = {
      testing::SampleCamera("cam1", dlts[0], motion, {.noise_px = 0.3, .seed = 1}),
      testing::SampleCamera("cam2", dlts[1], motion, {.offset_s = 0.0, .noise_px = 0.3, .seed = 2})};
  const SyncResult whole = FindOffsets(CamerasInMemory(cams), dlts, {});
  ASSERT_TRUE(whole.ok);
  const DriftReport d = OffsetsInWindows(CamerasInMemory(cams), dlts, whole, {}, 3);
  ASSERT_EQ(d.windows.size(), 3u);
  const CameraSync& last = d.windows.back().cameras[1];
  ASSERT_TRUE(last.note.empty()) << "determined, as the offset search sees it: " << last.note;
  EXPECT_GT(last.ci95_s[1] - last.ci95_s[0], last.frame_period_s) << "wider than a frame";
  EXPECT_FALSE(d.moves) << d.summary;
  EXPECT_NE(d.summary.find("ms?]"), std::string::npos) << d.summary;
  EXPECT_NE(d.summary.find("steady"), std::string::npos) << "the first two windows pin it: " << d.summary;
}

}  // namespace
}  // namespace dltsync
