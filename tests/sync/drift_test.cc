#include "dltsync/sync/drift.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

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

// 10 windows along 100 s whose local offsets follow eq. (1) for a clock,
// each +/-0.1 ms; window `outlier` found another minimum (a repetitive
// movement) 0.4 s away.
DriftReport WindowsOfAClock(double rate, double offset_s, int outlier) {
  DriftReport report;
  for (int w = 0; w < 10; ++w) {
    WindowOffsets win;
    win.begin_s = 10.0 * w;
    win.end_s = 10.0 * (w + 1);
    win.ok = true;
    win.cameras.resize(2);
    win.cameras[0].is_reference = true;
    CameraSync& s = win.cameras[1];
    s.frame_period_s = 0.02;
    const double t = 10.0 * w + 5.0;
    s.offset_s = t * (1.0 - 1.0 / rate) + offset_s / rate + (w == outlier ? 0.4 : 0.0);
    s.ci95_s[0] = s.offset_s - 1e-4;
    s.ci95_s[1] = s.offset_s + 1e-4;
    report.windows.push_back(win);
  }
  return report;
}

TEST(FitClock, TheRateAndOffsetOfWindowsThatFollowAClock) {
  const WindowClock clock = FitClock(WindowsOfAClock(1.00005, 0.02, 3), 1, true);
  ASSERT_TRUE(clock.ok);
  EXPECT_EQ(clock.windows, 9);
  EXPECT_EQ(clock.left_out, 1);
  EXPECT_NEAR(clock.rate, 1.00005, 1e-12);
  EXPECT_NEAR(clock.offset_s, 0.02, 1e-10);
  // Half the interval is 1.96 sigma / sqrt(sum (T_w - mean)^2): 0.1 ms over
  // sqrt(8000) s for these 9 window centres, about 1.1 ppm.
  EXPECT_NEAR(clock.rate_ci95[1] - clock.rate, 1e-4 / std::sqrt(8000.0), 1e-8);
  EXPECT_LE(clock.offset_ci95_s[0], 0.02);
  EXPECT_GE(clock.offset_ci95_s[1], 0.02);
  EXPECT_EQ(clock.scatter, 1.0);
  // With the rate held at 1 the local offsets scatter by 5 ms, far more
  // than their intervals: the interval grows with them.
  const WindowClock fixed = FitClock(WindowsOfAClock(1.00005, 0.02, -1), 1, false);
  ASSERT_TRUE(fixed.ok);
  EXPECT_EQ(fixed.rate, 1.0);
  EXPECT_NEAR(fixed.offset_s, 50.0 * (1.0 - 1.0 / 1.00005) + 0.02 / 1.00005, 1e-12);  // the mean of eq. (1)
  EXPECT_GT(fixed.scatter, 10.0);
  EXPECT_GT(fixed.offset_ci95_s[1] - fixed.offset_s, 5e-4);
  // Too few windows pin it: no clock.
  DriftReport few = WindowsOfAClock(1.0, 0.0, -1);
  few.windows.resize(3);
  EXPECT_FALSE(FitClock(few, 1, true).ok);
}

TEST(FitClock, EachWindowAtTheTimeItsPointsPinnedItAt) {
  // A phone 960 ppm slow: across a 10 s window its local offset moves by
  // 9.6 ms, and the windows' points pinned it 0.3 to 2.1 s after their
  // centres. Read at the centres, the same offsets give another clock.
  const double rate = 1.0 - 960e-6, offset = 0.02;
  DriftReport report = WindowsOfAClock(rate, offset, -1);
  for (size_t w = 0; w < report.windows.size(); ++w) {
    CameraSync& s = report.windows[w].cameras[1];
    s.pinned_at_s = 10.0 * w + 5.0 + 0.3 + 0.2 * w;
    s.offset_s = s.pinned_at_s * (1.0 - 1.0 / rate) + offset / rate;
    s.ci95_s[0] = s.offset_s - 1e-4;
    s.ci95_s[1] = s.offset_s + 1e-4;
  }
  const WindowClock clock = FitClock(report, 1, true);
  ASSERT_TRUE(clock.ok);
  EXPECT_NEAR(clock.rate, rate, 1e-12);
  EXPECT_NEAR(clock.offset_s, offset, 1e-10);
  for (WindowOffsets& w : report.windows) w.cameras[1].pinned_at_s = std::numeric_limits<double>::quiet_NaN();
  const WindowClock at_centres = FitClock(report, 1, true);
  ASSERT_TRUE(at_centres.ok);
  EXPECT_GT(std::abs(at_centres.offset_s - offset), 1e-4);
  EXPECT_GT(std::abs(at_centres.rate - rate), 1e-5);
}

TEST(FitClock, ALineSteeperThanAnyCameraClockIsImplausible) {
  // Windows pinned at different repeats of a movement can lie on a line
  // (+148,100 ppm on a rendered 5-minute recording searched over +/-100 s).
  const WindowClock steep = FitClock(WindowsOfAClock(1.1481, 0.02, -1), 1, true);
  ASSERT_TRUE(steep.ok);
  EXPECT_NEAR(steep.rate, 1.1481, 1e-9);
  EXPECT_FALSE(PlausibleClockRate(steep.rate));
  EXPECT_NE(ImplausibleClockNote(steep.rate).find("+148100.0 ppm"), std::string::npos);
  // Real clocks: quartz, the worst phone seen (-960 ppm), 29.97 fps stamped 30.
  for (double rate : {1.00005, 1.0 - 960e-6, 29.97 / 30.0, 30.0 / 29.97}) EXPECT_TRUE(PlausibleClockRate(rate)) << rate;
}

}  // namespace
}  // namespace dltsync
