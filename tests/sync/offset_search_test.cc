#include "dltsync/sync/offset_search.h"

#include <gtest/gtest.h>

#include "synthetic_motion.h"

namespace dltsync {
namespace {

using testing::GiantCircleLandmark;
using testing::GymCameras;
using testing::Motion;
using testing::SampleCamera;
using testing::Sampling;

Motion Circles(bool periodic = false) {
  return [periodic](int m, double t) { return GiantCircleLandmark(m, t, periodic); };
}

SyncResult SyncTwo(double offset_s, double noise_px, std::uint32_t seed, SyncOptions options = {}, double rate = 1.0) {
  const auto dlts = GymCameras(2);
  Sampling ref{.noise_px = noise_px, .seed = seed};
  Sampling other{.offset_s = offset_s, .rate = rate, .noise_px = noise_px, .seed = seed + 1000};
  std::vector<CameraData> cams = {SampleCamera("cam1", dlts[0], Circles(), ref),
                                  SampleCamera("cam2", dlts[1], Circles(), other)};
  return FindOffsets(cams, dlts, options);
}

class TwoCameraOffsets : public ::testing::TestWithParam<double> {};

TEST_P(TwoCameraOffsets, RecoveredWellUnderOneTwentiethOfAFrame) {
  const double frame_s = 1.0 / 50;
  const double offset_s = GetParam();
  const SyncResult r = SyncTwo(offset_s, 0.3, 5);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.cameras.size(), 2u);
  const CameraSync& c = r.cameras[1];
  EXPECT_TRUE(c.note.empty()) << c.note;
  EXPECT_NEAR(c.offset_s, offset_s, frame_s / 20);
  EXPECT_LE(c.ci95_s[0], c.offset_s);
  EXPECT_GE(c.ci95_s[1], c.offset_s);
  EXPECT_LT(c.ci95_s[1] - c.ci95_s[0], frame_s / 10);
  EXPECT_EQ(c.candidates.size(), 1u);
  EXPECT_GT(c.k, 0.0);
  EXPECT_EQ(r.markers_used, testing::kNumLandmarks);
}

INSTANTIATE_TEST_SUITE_P(Offsets, TwoCameraOffsets,
                         ::testing::Values(0.0, 0.37 / 50, 0.5 / 50, -3.0 / 50, 7.21 / 50, 1.3137, -1.618));

TEST(FindOffsets, NoiselessDataGiveTheOffsetToMicroseconds) {
  const SyncResult r = SyncTwo(0.4321 / 50, 0.0, 1);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_NEAR(r.cameras[1].offset_s, 0.4321 / 50, 2e-6);
  EXPECT_LT(r.cameras[1].sigma, 1e-4);
}

// R as a function: its value at the offset found is the R that FindOffsets
// reports, and it rises away from it (the hyperbola's k: one frame off
// moves each point by about a frame of motion).
TEST(RmsDistanceFunction, IsTheObjectiveFindOffsetsMinimises) {
  const auto dlts = GymCameras(2);
  const double offset = 0.0137;
  std::vector<CameraData> cams = {SampleCamera("cam1", dlts[0], Circles(), {.noise_px = 0.3, .seed = 3}),
                                  SampleCamera("cam2", dlts[1], Circles(), {.offset_s = offset, .noise_px = 0.3, .seed = 4})};
  const SyncResult r = FindOffsets(cams, dlts, {});
  ASSERT_TRUE(r.ok) << r.message;
  const RmsDistanceFunction rms(cams, dlts, {});
  EXPECT_GT(rms.points(), 0);
  EXPECT_NEAR(rms({0.0, r.cameras[1].offset_s}), r.global_rms_distance, 1e-12);
  EXPECT_GT(rms({0.0, offset + 0.02}), 5.0 * rms({0.0, offset}));
  EXPECT_GT(rms({0.0, offset - 0.005}), rms({0.0, offset}));
  EXPECT_TRUE(std::isnan(rms({0.0})));
}

TEST(FindOffsets, GenlockedPairIsCalledGenlocked) {
  const SyncResult r = SyncTwo(0.0, 0.3, 9);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.genlock, GenlockVerdict::kGenlocked) << r.reason;
}

TEST(FindOffsets, HalfFieldOffsetIsNotGenlocked) {
  const SyncResult r = SyncTwo(0.010, 0.3, 9);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.genlock, GenlockVerdict::kNotGenlocked) << r.reason;
}

TEST(FindOffsets, ThreeCamerasJointly) {
  const auto dlts = GymCameras(3);
  std::vector<CameraData> cams = {
      SampleCamera("cam1", dlts[0], Circles(), {.noise_px = 0.3, .seed = 1}),
      SampleCamera("cam2", dlts[1], Circles(), {.offset_s = 0.0123, .noise_px = 0.3, .seed = 2}),
      SampleCamera("cam3", dlts[2], Circles(), {.offset_s = -0.4567, .noise_px = 0.3, .seed = 3})};
  const SyncResult r = FindOffsets(cams, dlts, {});
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_NEAR(r.cameras[1].offset_s, 0.0123, 0.001);
  EXPECT_NEAR(r.cameras[2].offset_s, -0.4567, 0.001);
  EXPECT_TRUE(r.determined);
}

TEST(FindOffsets, FreeRateRecoversAClockThatRunsFast) {
  SyncOptions options;
  options.free_rate = true;
  const double rate = 1.0 + 300e-6;
  const SyncResult r = SyncTwo(0.2345, 0.3, 4, options, rate);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_NEAR(r.cameras[1].offset_s, 0.2345, 0.001);
  EXPECT_NEAR(r.cameras[1].rate, rate, 60e-6);
}

TEST(FindOffsets, StaticSceneIsUndetermined) {
  const auto dlts = GymCameras(2);
  const Motion still = [](int m, double) { return GiantCircleLandmark(m, 0.3, false); };
  std::vector<CameraData> cams = {SampleCamera("cam1", dlts[0], still, {.noise_px = 0.3, .seed = 1}),
                                  SampleCamera("cam2", dlts[1], still, {.offset_s = 0.1, .noise_px = 0.3, .seed = 2})};
  const SyncResult r = FindOffsets(cams, dlts, {});
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.genlock, GenlockVerdict::kUndetermined);
  EXPECT_FALSE(r.determined);
  EXPECT_FALSE(r.reason.empty());
}

TEST(FindOffsets, ExactlyPeriodicMotionIsAmbiguous) {
  const auto dlts = GymCameras(2);
  std::vector<CameraData> cams = {
      SampleCamera("cam1", dlts[0], Circles(true), {.noise_px = 0.3, .seed = 1}),
      SampleCamera("cam2", dlts[1], Circles(true), {.offset_s = 0.1, .noise_px = 0.3, .seed = 2})};
  const SyncResult r = FindOffsets(cams, dlts, {});
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.ambiguous);
  EXPECT_GE(r.cameras[1].candidates.size(), 2u);
  EXPECT_EQ(r.genlock, GenlockVerdict::kUndetermined);
  // The true offset is among the candidates, and they are a period apart.
  bool found = false;
  for (const auto& c : r.cameras[1].candidates) found |= std::abs(c.offset_s - 0.1) < 0.002;
  EXPECT_TRUE(found);
  // Narrowing the range to less than a period resolves it.
  SyncOptions narrow;
  narrow.max_offset_s = 0.5;
  const SyncResult n = FindOffsets(cams, dlts, narrow);
  ASSERT_TRUE(n.ok) << n.message;
  EXPECT_FALSE(n.ambiguous);
  EXPECT_NEAR(n.cameras[1].offset_s, 0.1, 0.001);
}

TEST(FindOffsets, RecordingsThatCannotOverlapAreAnError) {
  // cam2's clock reads 5 s at its first frame; within +/-1 s of offset its
  // 1 s recording can never overlap cam1's 2 s by half of the shorter.
  SyncOptions options;
  options.max_offset_s = 1.0;
  const auto dlts = GymCameras(2);
  std::vector<CameraData> cams = {SampleCamera("cam1", dlts[0], Circles(), {.duration_s = 2}),
                                  SampleCamera("cam2", dlts[1], Circles(), {.duration_s = 1})};
  for (Track& t : cams[1].tracks)
    for (TrackSample& s : t.samples) s.time_s += 5.0;
  cams[1].first_time_s += 5.0;
  cams[1].last_time_s += 5.0;
  const SyncResult r = FindOffsets(cams, dlts, options);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("overlap"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace dltsync
