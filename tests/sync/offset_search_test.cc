#include "dltsync/sync/offset_search.h"

#include <gtest/gtest.h>

#include "dltsync/core/camera_source.h"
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
  return FindOffsets(CamerasInMemory(cams), dlts, options);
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

// Weighted rows (a keypoint's likelihood): in cam2, five markers are seen
// where they were 3 frames later for 20 frames of every 50 (a detector that
// lags), and those rows have weight 0.02. Unweighted, the lag pulls the
// offset by 0.57 ms (measured); weighted, by 0.03 ms, the clean data's 0.005
// ms give or take the noise.
TEST(FindOffsets, WeightsDiscountTheRowsTheyFlag) {
  const auto dlts = GymCameras(2);
  const double truth_s = 0.0137, lag_s = 3.0 / 50;
  std::vector<CameraData> cams = {
      SampleCamera("cam1", dlts[0], Circles(), {.noise_px = 0.3, .seed = 11}),
      SampleCamera("cam2", dlts[1], Circles(), {.offset_s = truth_s, .noise_px = 0.3, .seed = 12})};
  const SyncResult clean = FindOffsets(CamerasInMemory(cams), dlts, {});
  const auto lagging = [](const TrackSample& s, int m) { return m < 5 && s.frame % 50 < 20; };
  for (Track& t : cams[1].tracks) {
    const int m = std::stoi(t.marker.substr(3));
    for (TrackSample& s : t.samples)
      if (lagging(s, m)) {
        const Eigen::Vector2d uv = dlts[1].Project(GiantCircleLandmark(m, s.time_s + truth_s + lag_s, false));
        s.u_px = uv.x(), s.v_px = uv.y();
      }
  }
  const SyncResult unweighted = FindOffsets(CamerasInMemory(cams), dlts, {});
  for (Track& t : cams[1].tracks)
    for (TrackSample& s : t.samples)
      if (lagging(s, std::stoi(t.marker.substr(3)))) s.weight = 0.02f;
  const SyncResult weighted = FindOffsets(CamerasInMemory(cams), dlts, {});
  ASSERT_TRUE(clean.ok && unweighted.ok && weighted.ok);
  const double clean_error = clean.cameras[1].offset_s - truth_s;
  const double unweighted_error = unweighted.cameras[1].offset_s - truth_s;
  const double weighted_error = weighted.cameras[1].offset_s - truth_s;
  std::printf("offset error: %+.3f ms clean, %+.3f ms with the lag unweighted, %+.3f ms weighted\n", clean_error * 1e3,
              unweighted_error * 1e3, weighted_error * 1e3);
  EXPECT_GT(std::abs(unweighted_error), 0.0003) << "the lag must bias the unweighted offset for this to test anything";
  EXPECT_LT(std::abs(weighted_error), 0.0001);
  EXPECT_LT(std::abs(weighted_error), std::abs(unweighted_error) / 4);
  EXPECT_LE(weighted.cameras[1].ci95_s[0], truth_s);
  EXPECT_GE(weighted.cameras[1].ci95_s[1], truth_s);
}

// R as a function: its value at the offset found is the R that FindOffsets
// reports, and it rises away from it (the hyperbola's k: one frame off
// moves each point by about a frame of motion).
TEST(RmsDistanceFunction, IsTheObjectiveFindOffsetsMinimises) {
  const auto dlts = GymCameras(2);
  const double offset = 0.0137;
  std::vector<CameraData> cams = {
      SampleCamera("cam1", dlts[0], Circles(), {.noise_px = 0.3, .seed = 3}),
      SampleCamera("cam2", dlts[1], Circles(), {.offset_s = offset, .noise_px = 0.3, .seed = 4})};
  const SyncResult r = FindOffsets(CamerasInMemory(cams), dlts, {});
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
  const SyncResult r = FindOffsets(CamerasInMemory(cams), dlts, {});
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
  // The rate's interval, by the bootstrap of the joint refinement.
  EXPECT_LE(r.cameras[1].rate_ci95[0], rate);
  EXPECT_GE(r.cameras[1].rate_ci95[1], rate);
  EXPECT_LT(r.cameras[1].rate_ci95[1] - r.cameras[1].rate_ci95[0], 100e-6);
  EXPECT_EQ(r.cameras[0].rate_ci95[0], 1.0);
  std::printf("rate %+.1f ppm, 95%% interval [%+.1f, %+.1f] ppm (truth +300)\n", (r.cameras[1].rate - 1) * 1e6,
              (r.cameras[1].rate_ci95[0] - 1) * 1e6, (r.cameras[1].rate_ci95[1] - 1) * 1e6);
}

TEST(FindOffsets, StaticSceneIsUndetermined) {
  const auto dlts = GymCameras(2);
  const Motion still = [](int m, double) { return GiantCircleLandmark(m, 0.3, false); };
  std::vector<CameraData> cams = {SampleCamera("cam1", dlts[0], still, {.noise_px = 0.3, .seed = 1}),
                                  SampleCamera("cam2", dlts[1], still, {.offset_s = 0.1, .noise_px = 0.3, .seed = 2})};
  const SyncResult r = FindOffsets(CamerasInMemory(cams), dlts, {});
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
  const SyncResult r = FindOffsets(CamerasInMemory(cams), dlts, {});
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
  const SyncResult n = FindOffsets(CamerasInMemory(cams), dlts, narrow);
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
  const SyncResult r = FindOffsets(CamerasInMemory(cams), dlts, options);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("overlap"), std::string::npos) << r.message;
}

// Long recordings are synchronised from windows of the reference, the other
// cameras read in parts (SyncOptions::sync_span_s): here 10 s recordings
// with a span of 3 s, so three 1 s windows, and the coarse scan over the
// whole allowed range (+/-5 s) in parts of 3 s. The offset and its interval
// agree with those from the whole recordings, within what 3 s instead of
// 10 s of data allow.
TEST(FindOffsets, LongRecordingsAreSynchronisedInWindows) {
  const auto dlts = GymCameras(3);
  const double offsets[] = {0.0, 0.2345, -1.0123};
  std::vector<CameraData> cams;
  for (int c = 0; c < 3; ++c)
    cams.push_back(SampleCamera("cam" + std::to_string(c + 1), dlts[c], Circles(),
                                {.offset_s = offsets[c], .noise_px = 0.3, .seed = 11u + c}));
  std::vector<CameraData> pair = {cams[0], cams[1]};
  const std::vector<Dlt> pair_dlts = {dlts[0], dlts[1]};
  SyncOptions windowed;
  windowed.sync_span_s = 3.0;
  windowed.sync_windows = 3;
  const auto windows = SyncWindows(cams[0], windowed);
  ASSERT_EQ(windows.size(), 3u);
  EXPECT_NEAR(windows[1].begin_s, 4.49, 0.02);
  EXPECT_NEAR(windows[1].end_s - windows[1].begin_s, 1.0, 1e-9);
  const SyncResult whole = FindOffsets(CamerasInMemory(pair), pair_dlts, {});
  const SyncResult parts = FindOffsets(CamerasInMemory(pair), pair_dlts, windowed);
  ASSERT_TRUE(whole.ok && parts.ok) << whole.message << parts.message;
  const CameraSync& w = whole.cameras[1];
  const CameraSync& p = parts.cameras[1];
  EXPECT_TRUE(p.note.empty()) << p.note;
  EXPECT_NEAR(p.offset_s, offsets[1], 1.0 / 50 / 20);
  EXPECT_LE(p.ci95_s[0], offsets[1]);
  EXPECT_GE(p.ci95_s[1], offsets[1]);
  EXPECT_NEAR(p.offset_s, w.offset_s, 0.5 * (p.ci95_s[1] - p.ci95_s[0]));
  // 3 s of 10: the interval is wider, about sqrt(10 / 3) times.
  EXPECT_GT(p.ci95_s[1] - p.ci95_s[0], w.ci95_s[1] - w.ci95_s[0]);
  EXPECT_LT(parts.frames_used, whole.frames_used / 2);
  // Read in parts, the other camera's coarse curve is the whole one: with a
  // reference of 2.9 s (used whole, so the same coarse points), cam2's 10 s
  // are scanned in parts of 3 s, and the splines near the parts' ends are
  // those of the whole tracks.
  std::vector<CameraData> short_ref = {
      SampleCamera("cam1", dlts[0], Circles(), {.duration_s = 2.9, .noise_px = 0.3, .seed = 5}), cams[1]};
  const SyncResult a = FindOffsets(CamerasInMemory(short_ref), pair_dlts, {});
  const SyncResult b = FindOffsets(CamerasInMemory(short_ref), pair_dlts, windowed);
  ASSERT_TRUE(a.ok && b.ok) << a.message << b.message;
  const auto& curve_whole = a.cameras[1].curve;
  const auto& curve_parts = b.cameras[1].curve;
  ASSERT_EQ(curve_parts.size(), curve_whole.size());
  double worst = 0.0;
  for (size_t i = 0; i < curve_parts.size(); ++i) {
    EXPECT_EQ(curve_parts[i].first, curve_whole[i].first);
    worst = std::max(worst, std::abs(curve_parts[i].second / curve_whole[i].second - 1.0));
  }
  EXPECT_LT(worst, 1e-3) << "largest relative difference of R between the parts' and the whole curve";
  EXPECT_NEAR(b.cameras[1].offset_s, a.cameras[1].offset_s, 1e-5);
  std::printf("coarse curves differ by %.3g at most (relative); offsets %+.7f (whole) %+.7f (parts) s\n", worst,
              a.cameras[1].offset_s, b.cameras[1].offset_s);
  // Three cameras, jointly, and a free rate, in windows.
  const SyncResult three = FindOffsets(CamerasInMemory(cams), dlts, windowed);
  ASSERT_TRUE(three.ok) << three.message;
  EXPECT_NEAR(three.cameras[1].offset_s, offsets[1], 0.001);
  EXPECT_NEAR(three.cameras[2].offset_s, offsets[2], 0.001);
  SyncOptions free_rate = windowed;
  free_rate.free_rate = true;
  const SyncResult rate = FindOffsets(CamerasInMemory(pair), pair_dlts, free_rate);
  ASSERT_TRUE(rate.ok) << rate.message;
  EXPECT_NEAR(rate.cameras[1].offset_s, offsets[1], 0.001);
  EXPECT_NEAR(rate.cameras[1].rate, 1.0, 100e-6);
}

}  // namespace
}  // namespace dltsync
