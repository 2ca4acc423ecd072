// Rolling shutters (core/rolling_shutter.h) against analytic truth: giant
// circles seen by gym cameras whose rows are read out over 15 ms (50
// frames/s) or 30 ms (30 frames/s), each observation at its own row's
// instant. Ignoring the line time biases the offset by many times the
// noise bound; giving it brings the error back to the bound; a genlocked
// pair of rolling-shutter cameras comes out genlocked.
#include "dltsync/core/rolling_shutter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "dltsync/core/camera_source.h"
#include "dltsync/sync/offset_bound.h"
#include "dltsync/sync/offset_search.h"
#include "dltsync/sync/residual_noise.h"
#include "dltsync/sync/trajectories.h"
#include "synthetic_motion.h"

namespace dltsync {
namespace {

using testing::GiantCircleLandmark;
using testing::kNumLandmarks;
using testing::Sampling;

constexpr double kDuration = 4.0;
constexpr double kNoisePx = 0.3;
constexpr double kRows = 720.0;

Eigen::Vector3d Circling(int m, double t) { return GiantCircleLandmark(m, t, false); }

// One camera named `name` whose marker "a" is seen at row v(f) of frame f,
// stamped f * 20 ms.
std::vector<CameraData> OneMarker(const std::string& name, const std::function<double(int)>& row_of_frame) {
  std::vector<DigitisedRow> rows;
  for (int f = 0; f < 10; ++f) rows.push_back({f, f * 0.02, "a", 100.0, row_of_frame(f)});
  CameraData camera;
  DigitisedIssues issues;
  std::string error;
  EXPECT_TRUE(BuildCameraData(name, rows, &camera, &issues, &error)) << error;
  return {camera};
}

TEST(RollingShutterCameras, MovesEachSampleToItsRowsInstant) {
  const std::vector<CameraData> cameras = OneMarker("cam1", [](int f) { return 100.0 + 20.0 * f; });
  const CamerasInMemory stamped(cameras);
  const double line_time = 1e-5;
  const RollingShutterCameras instants(stamped, std::vector<double>{line_time});
  std::shared_ptr<const CameraData> part;
  std::string error;
  // Frame 5 is stamped 0.1 s and seen at row 200: at 0.102 s.
  ASSERT_TRUE(instants.Load(0, {{0.1015, 0.125}}, nullptr, &part, &error)) << error;
  ASSERT_EQ(part->tracks.size(), 1u);
  const std::vector<TrackSample>& s = part->tracks[0].samples;
  ASSERT_EQ(s.size(), 2u);  // frames 5 (0.102 s) and 6 (0.1222 s); frame 4 at 0.0818 s is out
  EXPECT_EQ(s[0].frame, 5);
  EXPECT_DOUBLE_EQ(s[0].time_s, 0.1 + line_time * 200.0);
  EXPECT_DOUBLE_EQ(s[1].time_s, 0.12 + line_time * 220.0);
  double first = 0, last = 0;
  ASSERT_TRUE(instants.SampleTimesIn(0, 0.0, 1.0, &first, &last));
  EXPECT_DOUBLE_EQ(first, 0.0 + line_time * 100.0);
  EXPECT_DOUBLE_EQ(last, 0.18 + line_time * 280.0);
}

TEST(RollingShutterCameras, RefusesAReadoutLongerThanAFrame) {
  const std::vector<CameraData> cameras = OneMarker("cam2", [](int) { return 600.0; });
  const CamerasInMemory stamped(cameras);
  // 0.05 ms a row (a readout in ms given as s would be far worse): row 600 is
  // 30 ms after its stamp, more than the 20 ms frame.
  const RollingShutterCameras instants(stamped, std::vector<double>{5e-5});
  std::shared_ptr<const CameraData> part;
  std::string error;
  EXPECT_FALSE(instants.LoadWhole(0, &part, &error));
  EXPECT_NE(error.find("cam2"), std::string::npos) << error;
  EXPECT_NE(error.find("seconds per row"), std::string::npos) << error;
}

// Two gym cameras at `fps` with readouts readout_s[c] over the 720 rows;
// cam2's offset `offset_s`. The offset found with the line times given (or
// ignored), its error, and the Cramer-Rao bound of the same problem.
struct Trial {
  double error_s = 0.0;
  double bound_s = 0.0;              // the line times known
  double bound_second_free_s = 0.0;  // cam2's line time an unknown too
  double bound_both_free_s = 0.0;    // both line times unknowns
  SyncResult result;
  std::vector<CameraData> cameras;
};

// How the search is told of the line times (kSecondFree: cam1's given,
// cam2's estimated).
enum class LineTimes { kIgnored, kGiven, kFree, kSecondFree };

Trial RunTrial(double fps, const std::array<double, 2>& readout_s, double offset_s, std::uint32_t seed,
               LineTimes line_times) {
  const std::vector<Dlt> dlts = testing::GymCameras(2);
  std::vector<CameraData> cameras;
  std::vector<Sampling> sampling(2);
  for (int c = 0; c < 2; ++c) {
    sampling[c].fps = fps;
    sampling[c].duration_s = kDuration;
    sampling[c].offset_s = c == 0 ? 0.0 : offset_s;
    sampling[c].noise_px = kNoisePx;
    sampling[c].seed = seed * 10 + c;
    sampling[c].line_time_s = readout_s[c] / kRows;
    cameras.push_back(testing::SampleCamera("cam" + std::to_string(c + 1), dlts[c], Circling, sampling[c]));
  }
  SyncOptions options;
  options.bootstrap_replicates = 100;
  if (line_times == LineTimes::kGiven) options.line_time_s = {sampling[0].line_time_s, sampling[1].line_time_s};
  if (line_times == LineTimes::kFree) options.line_time_s = {NAN};  // both free
  if (line_times == LineTimes::kSecondFree) options.line_time_s = {sampling[0].line_time_s, NAN};
  Trial trial;
  trial.result = FindOffsets(CamerasInMemory(cameras), dlts, options);
  trial.cameras = cameras;
  trial.error_s = trial.result.cameras[1].offset_s - offset_s;
  // The bound at the true instants: every observation at its row's.
  std::vector<BoundTrack> tracks(kNumLandmarks);
  const int frames = static_cast<int>(std::round(kDuration * fps));
  for (int m = 0; m < kNumLandmarks; ++m) {
    tracks[m].seen_at_s.resize(2);
    for (int f = 0; f < frames; ++f) {
      const double t = f / fps;
      double instant[2];
      for (int c = 0; c < 2; ++c)
        testing::SeenAtItsRow([&](const Eigen::Vector3d& x) { return dlts[c].Project(x); }, Circling, m, t, sampling[c],
                              &instant[c]);
      tracks[m].ref_times_s.push_back(instant[0]);
      tracks[m].positions.push_back(Circling(m, instant[0]));
      if (instant[1] > 0.05 && instant[1] < kDuration - 0.1) tracks[m].seen_at_s[1].push_back(instant[1]);
    }
  }
  trial.bound_s = OffsetCramerRaoBound(dlts, {kNoisePx, kNoisePx}, 0, tracks).offset_sd_s[1];
  BoundUnknowns second_free;
  second_free.line_time_free = {false, true};
  trial.bound_second_free_s = OffsetCramerRaoBound(dlts, {kNoisePx, kNoisePx}, 0, tracks, second_free).offset_sd_s[1];
  BoundUnknowns both_free;
  both_free.line_time_free = {true, true};
  trial.bound_both_free_s = OffsetCramerRaoBound(dlts, {kNoisePx, kNoisePx}, 0, tracks, both_free).offset_sd_s[1];
  return trial;
}

struct Summary {
  double mean_error_s = 0.0;  // signed: a bias keeps its sign
  double rms_error_s = 0.0;
  double bound_s = 0.0;
};

Summary Summarise(double fps, const std::array<double, 2>& readout_s, LineTimes line_times) {
  const double offsets[] = {0.0123, -0.0371, 0.0057};
  Summary s;
  for (int i = 0; i < 3; ++i) {
    const Trial t = RunTrial(fps, readout_s, offsets[i], 7 + i, line_times);
    EXPECT_TRUE(t.result.ok && t.result.determined) << t.result.message << t.result.cameras[1].note;
    s.mean_error_s += t.error_s / 3;
    s.rms_error_s += t.error_s * t.error_s / 3;
    s.bound_s += t.bound_s / 3;
  }
  s.rms_error_s = std::sqrt(s.rms_error_s);
  return s;
}

// min_bias: the bias ignoring the line times must reach, in bounds.
void ExpectBiasedWhenIgnoredAndAtTheBoundWhenKnown(double fps, const std::array<double, 2>& readout_s,
                                                   double min_bias) {
  const Summary ignored = Summarise(fps, readout_s, LineTimes::kIgnored);
  const Summary known = Summarise(fps, readout_s, LineTimes::kGiven);
  std::printf(
      "%.0f frames/s, readouts %.0f and %.0f ms: line times ignored, mean error %+.4f ms; given, RMS error "
      "%.4f ms; bound %.4f ms\n",
      fps, readout_s[0] * 1e3, readout_s[1] * 1e3, ignored.mean_error_s * 1e3, known.rms_error_s * 1e3,
      known.bound_s * 1e3);
  EXPECT_GT(std::abs(ignored.mean_error_s), min_bias * known.bound_s);
  EXPECT_LT(known.rms_error_s, 2.0 * known.bound_s);
}

// Both cameras see the body at about the same rows, so ignoring the line
// times mostly cancels: the bias left is the line time times the rows'
// difference between the views (about 6 bounds here).
TEST(RollingShutterSync, BothCamerasRolling15MsAt50Fps) {
  ExpectBiasedWhenIgnoredAndAtTheBoundWhenKnown(50, {0.015, 0.015}, 4.0);
}

// One camera rolling: ignoring it puts the offset at about the line time
// times the body's mean row (hundreds of bounds).
TEST(RollingShutterSync, OneCameraRolling30MsAt30FpsTheOtherGlobal) {
  ExpectBiasedWhenIgnoredAndAtTheBoundWhenKnown(30, {0.030, 0.0}, 100.0);
}

// A rolling shutter left out leaves R far above what the detections' noise
// alone would (sync/residual_noise.h), and the warning names it; with the
// line times given, R is the noise's and nothing is said.
TEST(RollingShutterSync, ALineTimeLeftOutLeavesFarMoreThanTheNoise) {
  const Trial ignored = RunTrial(30, {0.030, 0.0}, 0.0123, 7, LineTimes::kIgnored);
  const Trial given = RunTrial(30, {0.030, 0.0}, 0.0123, 7, LineTimes::kGiven);
  ASSERT_TRUE(ignored.result.ok && given.result.ok);
  const double ratio_ignored = ignored.result.global_rms_distance / ignored.result.noise_rms_distance;
  const double ratio_given = given.result.global_rms_distance / given.result.noise_rms_distance;
  std::printf("R over the noise's: %.2f with the line times ignored, %.2f given\n", ratio_ignored, ratio_given);
  EXPECT_GT(ratio_ignored, kUnexplainedResidualFactor);
  EXPECT_NE(ignored.result.residual_note.find("rolling shutter"), std::string::npos) << ignored.result.residual_note;
  EXPECT_GT(ratio_given, 0.5);
  EXPECT_LT(ratio_given, 2.0);
  EXPECT_TRUE(given.result.residual_note.empty()) << given.result.residual_note;
}

// Genlocked rolling-shutter cameras start every frame together: with their
// line times known they come out genlocked.
TEST(RollingShutterSync, AGenlockedRollingPairIsGenlocked) {
  const Trial known = RunTrial(50, {0.015, 0.015}, 0.0, 3, LineTimes::kGiven);
  ASSERT_TRUE(known.result.ok) << known.result.message;
  EXPECT_EQ(known.result.genlock, GenlockVerdict::kGenlocked) << known.result.reason;
  EXPECT_DOUBLE_EQ(known.result.cameras[1].line_time_s, 0.015 / kRows);
  const Trial mixed = RunTrial(50, {0.015, 0.0}, 0.0, 4, LineTimes::kGiven);
  ASSERT_TRUE(mixed.result.ok) << mixed.result.message;
  EXPECT_EQ(mixed.result.genlock, GenlockVerdict::kGenlocked) << mixed.result.reason;
  const Trial ignored = RunTrial(50, {0.015, 0.0}, 0.0, 4, LineTimes::kIgnored);
  std::printf("genlocked, one camera rolling over 15 ms: offset %+.4f ms given the line time, %+.4f ms ignoring it\n",
              mixed.error_s * 1e3, ignored.error_s * 1e3);
  EXPECT_EQ(ignored.result.genlock, GenlockVerdict::kNotGenlocked) << ignored.result.reason;
}

// Line times estimated with the offsets (--line-time free, both cameras):
// the offsets within 3 times the bound of the problem with the line times
// known and within 2 times that of their own problem (both line times
// unknowns, offset_bound.h), each line time within 10% of the rig's
// longest, its interval holding the truth. On these 4 s the line times' errors reach 6% of the
// readout (their intervals are about +/-7%): a longer recording narrows them.
void ExpectLineTimesEstimated(double fps, const std::array<double, 2>& readout_s) {
  const double offsets[] = {0.0123, -0.0371, 0.0057};
  double sum_sq = 0.0, bound = 0.0, both_free = 0.0;
  for (int i = 0; i < 3; ++i) {
    const Trial t = RunTrial(fps, readout_s, offsets[i], 7 + i, LineTimes::kFree);
    ASSERT_TRUE(t.result.ok && t.result.determined) << t.result.message << t.result.cameras[1].note;
    sum_sq += t.error_s * t.error_s / 3;
    bound += t.bound_s / 3;
    both_free += t.bound_both_free_s / 3;
    for (int c = 0; c < 2; ++c) {
      const CameraSync& cs = t.result.cameras[c];
      const double truth = readout_s[c] / kRows;
      std::printf(
          "  %s: line time %.4e s (truth %.4e), 95%% interval [%.4e, %.4e]; offset error %+.4f ms, "
          "interval [%+.4f, %+.4f] ms %s\n",
          cs.name.c_str(), cs.line_time_s, truth, cs.line_time_ci95[0], cs.line_time_ci95[1], t.error_s * 1e3,
          (t.result.cameras[1].ci95_s[0] - offsets[i]) * 1e3, (t.result.cameras[1].ci95_s[1] - offsets[i]) * 1e3,
          cs.line_time_note.c_str());
      EXPECT_TRUE(cs.line_time_estimated);
      EXPECT_TRUE(cs.line_time_note.empty()) << cs.line_time_note;
      EXPECT_NEAR(cs.line_time_s, truth, 0.1 * std::max(readout_s[0], readout_s[1]) / kRows);
      EXPECT_LE(cs.line_time_ci95[0], truth);
      EXPECT_GE(cs.line_time_ci95[1], truth);
    }
  }
  const double rms = std::sqrt(sum_sq);
  std::printf(
      "%.0f frames/s, readouts %.0f and %.0f ms, line times free: offset RMS error %.4f ms, bound %.4f ms with the "
      "line times known, %.4f ms with both free\n",
      fps, readout_s[0] * 1e3, readout_s[1] * 1e3, rms * 1e3, bound * 1e3, both_free * 1e3);
  EXPECT_LT(rms, 3.0 * bound);
  EXPECT_GE(both_free, bound) << "two more unknowns cannot add information";
  EXPECT_LT(rms, 2.0 * both_free) << "within 2x the bound of its own problem";
}

TEST(RollingShutterSync, LineTimesEstimatedBothRolling15MsAt50Fps) { ExpectLineTimesEstimated(50, {0.015, 0.015}); }

TEST(RollingShutterSync, LineTimesEstimatedOneRolling30MsAt30Fps) { ExpectLineTimesEstimated(30, {0.030, 0.0}); }

// cam2's line time estimated (cam1 a global shutter): the offset against
// the bound of that same problem (offset_bound.h with cam2's line time
// free), which is wider than the bound with it known.
TEST(RollingShutterSync, ALineTimeEstimatedReachesTheBoundOfItsOwnProblem) {
  const double offsets[] = {0.0123, -0.0371, 0.0057};
  double sum_sq = 0.0, known = 0.0, free = 0.0;
  for (int i = 0; i < 3; ++i) {
    const Trial t = RunTrial(30, {0.0, 0.030}, offsets[i], 7 + i, LineTimes::kSecondFree);
    ASSERT_TRUE(t.result.ok && t.result.determined) << t.result.message << t.result.cameras[1].note;
    EXPECT_NEAR(t.result.cameras[1].line_time_s, 0.030 / kRows, 0.05 * 0.030 / kRows);
    sum_sq += t.error_s * t.error_s / 3;
    known += t.bound_s / 3;
    free += t.bound_second_free_s / 3;
  }
  const double rms = std::sqrt(sum_sq);
  std::printf(
      "cam2 read out over 30 ms at 30 frames/s, its line time estimated: offset RMS error %.4f ms; bound "
      "%.4f ms with the line time free, %.4f ms with it known\n",
      rms * 1e3, free * 1e3, known * 1e3);
  EXPECT_GT(free, known);
  EXPECT_LT(rms, 3.0 * free);
}

// Markers that keep to a few rows: a line time then only shifts every
// observation alike, as the offset does, and cannot be told from it.
TEST(RollingShutterSync, ALineTimeIsUndeterminedWhenTheMarkersSpanFewRows) {
  const std::vector<Dlt> dlts = testing::GymCameras(2);
  const testing::Motion sliding = [](int m, double t) {
    const double x = 1.2 * std::sin(1.3 * t) + 0.4 * std::sin(3.1 * t + 0.5);
    return Eigen::Vector3d(x + 0.1 * (m % 5), 0.1 * (m / 5) - 0.1, 2.0 + 0.001 * m);
  };
  std::vector<CameraData> cameras;
  for (int c = 0; c < 2; ++c) {
    Sampling s;
    s.duration_s = kDuration;
    s.offset_s = c == 0 ? 0.0 : 0.0123;
    s.noise_px = kNoisePx;
    s.seed = 40 + c;
    s.line_time_s = 0.015 / kRows;
    cameras.push_back(testing::SampleCamera("cam" + std::to_string(c + 1), dlts[c], sliding, s));
  }
  SyncOptions options;
  options.line_time_s = {NAN};
  options.rate_bootstrap_replicates = 20;  // each solve runs to the bound: enough to show it
  const SyncResult r = FindOffsets(CamerasInMemory(cameras), dlts, options);
  ASSERT_TRUE(r.ok) << r.message;
  for (const CameraSync& cs : r.cameras) {
    std::printf("%s: line time %.3e s, interval [%.3e, %.3e]: %s\n", cs.name.c_str(), cs.line_time_s,
                cs.line_time_ci95[0], cs.line_time_ci95[1], cs.line_time_note.c_str());
  }
  // Some line time is undetermined, for too few rows; so is the offset.
  const std::string why = r.cameras[0].line_time_note + r.cameras[1].line_time_note;
  EXPECT_NE(why.find("rows, too few to tell it from the offset"), std::string::npos) << why;
  EXPECT_FALSE(r.determined);
  EXPECT_NE(r.cameras[1].note.find("line time"), std::string::npos) << r.cameras[1].note;
  EXPECT_NE(r.genlock, GenlockVerdict::kGenlocked);
}

// 3D error at the stamps: RMS distance of the points reconstructed at the
// reference's frame stamps from where the body was then.
double TrajectoryRmsFromTruth(const std::vector<CameraData>& cameras, const std::vector<ClockMapping>& mappings) {
  double sum_sq = 0.0;
  int n = 0;
  std::string error;
  const bool ok = ReconstructTrajectories(
      CamerasInMemory(cameras), SyncOptions().splines, testing::GymCameras(2), mappings, 0, 60.0,
      [&](std::vector<TrajectorySample>&& samples, std::string*) {
        for (const TrajectorySample& s : samples) {
          sum_sq += (s.point_in_world - Circling(std::stoi(s.marker.substr(3)), s.time_s)).squaredNorm();
          ++n;
        }
        return true;
      },
      &error);
  EXPECT_TRUE(ok) << error;
  return n > 0 ? std::sqrt(sum_sq / n) : INFINITY;
}

// With the line times in the mappings every camera's spline is of its
// observations' instants, and the points stand where the body was at the
// stamps: as close as a global-shutter pair's with the same noise.
TEST(RollingShutterSync, TrajectoriesAreAtTheFrameStamps) {
  const Trial rolling = RunTrial(30, {0.030, 0.0}, 0.0123, 5, LineTimes::kGiven);
  const Trial global = RunTrial(30, {0.0, 0.0}, 0.0123, 5, LineTimes::kGiven);
  ASSERT_TRUE(rolling.result.ok && global.result.ok) << rolling.result.message << global.result.message;
  std::vector<ClockMapping> mappings(rolling.result.cameras.begin(), rolling.result.cameras.end());
  const double given = TrajectoryRmsFromTruth(rolling.cameras, mappings);
  for (ClockMapping& m : mappings) m.line_time_s = 0.0;
  const double ignored = TrajectoryRmsFromTruth(rolling.cameras, mappings);
  const double global_shutter = TrajectoryRmsFromTruth(
      global.cameras, std::vector<ClockMapping>(global.result.cameras.begin(), global.result.cameras.end()));
  std::printf(
      "3D at the stamps, mm RMS from the truth: %.2f with the line times, %.2f without, %.2f for a global "
      "shutter pair\n",
      given * 1e3, ignored * 1e3, global_shutter * 1e3);
  EXPECT_LT(given, 1.2 * global_shutter);
  EXPECT_GT(ignored, 10.0 * given);
}

}  // namespace
}  // namespace dltsync
