// The Cramer-Rao bound on the offset (sync/offset_bound.h) against the
// estimator it bounds: on analytic giant circles with Gaussian pixel noise,
// the spread of FindOffsets' errors over many trials stands at or above the
// bound and within a small factor of it; the bound scales with the noise,
// grows without motion into "undetermined", and shrinks as cameras are added.
#include "dltsync/sync/offset_bound.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "dltsync/core/camera_source.h"
#include "dltsync/sync/offset_search.h"
#include "synthetic_motion.h"

namespace dltsync {
namespace {

using testing::GiantCircleLandmark;

constexpr double kFps = 50.0;
constexpr double kDuration = 4.0;

std::vector<BoundTrack> AnalyticTracks(const std::vector<double>& offsets, bool still) {
  return testing::GiantCircleBoundTracks(offsets, kDuration, still, kFps);
}

TEST(OffsetBound, ScalesWithThePixelNoise) {
  const auto dlts = testing::GymCameras(2);
  const auto tracks = AnalyticTracks({0.0, 0.0123}, false);
  const OffsetBound a = OffsetCramerRaoBound(dlts, {0.3, 0.3}, 0, tracks);
  const OffsetBound b = OffsetCramerRaoBound(dlts, {0.6, 0.6}, 0, tracks);
  ASSERT_TRUE(a.determined);
  ASSERT_TRUE(b.determined);
  EXPECT_EQ(a.offset_sd_s[0], 0.0);
  EXPECT_NEAR(b.offset_sd_s[1] / a.offset_sd_s[1], 2.0, 1e-6);
  std::printf("bound at 0.3 px: %.4f ms\n", 1e3 * a.offset_sd_s[1]);
}

TEST(OffsetBound, StillMarkersLeaveTheOffsetUndetermined) {
  const auto dlts = testing::GymCameras(2);
  const OffsetBound bound = OffsetCramerRaoBound(dlts, {0.3, 0.3}, 0, AnalyticTracks({0.0, 0.0123}, true));
  EXPECT_FALSE(bound.determined);
  EXPECT_TRUE(std::isinf(bound.offset_sd_s[1]));
}

TEST(OffsetBound, AThirdCameraOnlyAddsInformation) {
  const auto dlts2 = testing::GymCameras(2), dlts3 = testing::GymCameras(3);
  const OffsetBound two = OffsetCramerRaoBound(dlts2, {0.3, 0.3}, 0, AnalyticTracks({0.0, 0.0123}, false));
  const OffsetBound three =
      OffsetCramerRaoBound(dlts3, {0.3, 0.3, 0.3}, 0, AnalyticTracks({0.0, 0.0123, -0.031}, false));
  ASSERT_TRUE(three.determined);
  EXPECT_LT(three.offset_sd_s[1], two.offset_sd_s[1]);
  EXPECT_TRUE(std::isfinite(three.offset_sd_s[2]));
}

// Line times as unknowns only take information away: each one free widens
// the bound, the reference's as well as the other camera's, and both free
// widen it further, while the motion (markers over hundreds of rows) still
// tells them from the offset.
TEST(OffsetBound, EveryFreeLineTimeWidensTheBoundTheReferencesToo) {
  const auto dlts = testing::GymCameras(2);
  const auto tracks = AnalyticTracks({0.0, 0.0123}, false);
  const auto bound = [&](std::vector<bool> free) {
    BoundUnknowns unknowns;
    unknowns.line_time_free = std::move(free);
    return OffsetCramerRaoBound(dlts, {0.3, 0.3}, 0, tracks, unknowns);
  };
  const OffsetBound known = bound({}), reference = bound({true, false}), other = bound({false, true}),
                    both = bound({true, true});
  ASSERT_TRUE(known.determined && reference.determined && other.determined && both.determined);
  EXPECT_GT(reference.offset_sd_s[1], known.offset_sd_s[1]);
  EXPECT_GT(other.offset_sd_s[1], known.offset_sd_s[1]);
  EXPECT_GE(both.offset_sd_s[1], std::max(reference.offset_sd_s[1], other.offset_sd_s[1]));
  std::printf("offset bound %.4f ms; with the reference's line time free %.4f, the other's %.4f, both %.4f\n",
              known.offset_sd_s[1] * 1e3, reference.offset_sd_s[1] * 1e3, other.offset_sd_s[1] * 1e3,
              both.offset_sd_s[1] * 1e3);
  // The line times' own bounds: 0 where known; each free one's finite, and
  // wider with the other free as well.
  EXPECT_EQ(known.line_time_sd_s, std::vector<double>(2, 0.0));
  EXPECT_EQ(reference.line_time_sd_s[1], 0.0);
  EXPECT_EQ(other.line_time_sd_s[0], 0.0);
  EXPECT_GT(reference.line_time_sd_s[0], 0.0);
  EXPECT_GT(other.line_time_sd_s[1], 0.0);
  EXPECT_GE(both.line_time_sd_s[0], reference.line_time_sd_s[0]);
  EXPECT_GE(both.line_time_sd_s[1], other.line_time_sd_s[1]);
  std::printf("line-time bounds (us a row): the reference's alone free %.4f, the other's %.4f; both %.4f and %.4f\n",
              1e6 * reference.line_time_sd_s[0], 1e6 * other.line_time_sd_s[1], 1e6 * both.line_time_sd_s[0],
              1e6 * both.line_time_sd_s[1]);
}

// With the calibration free the bound grows; with control points far more
// precise than the markers it falls back to the one with the cameras known,
// for the 11-parameter DLT and for the 16-parameter one (its distortion
// terms carried through the correction's derivative).
TEST(OffsetBound, TheCalibrationFreeBoundFallsToTheKnownCamerasOneWithPreciseControlPoints) {
  const auto tracks = AnalyticTracks({0.0, 0.0123}, false);
  for (int terms : {0, 5}) {
    auto dlts = testing::GymCameras(2);
    for (Dlt& dlt : dlts) {
      dlt.distortion_terms = terms;
      dlt.D = {-2e-8, 1e-14, 0.0, 1e-7, -1e-7};
    }
    const auto bound = [&](double control_px) {
      BoundUnknowns unknowns;
      unknowns.calibration =
          BoundCalibration{{testing::ControlFrame(), testing::ControlFrame()}, {control_px, control_px}};
      return OffsetCramerRaoBound(dlts, {0.05, 0.05}, 0, tracks, unknowns);
    };
    const OffsetBound known = OffsetCramerRaoBound(dlts, {0.05, 0.05}, 0, tracks);
    const OffsetBound precise = bound(1e-5), noisy = bound(0.5);
    ASSERT_TRUE(known.determined && precise.determined && noisy.determined) << terms;
    EXPECT_NEAR(precise.offset_sd_s[1] / known.offset_sd_s[1], 1.0, 0.02) << terms;
    EXPECT_GT(noisy.offset_sd_s[1], 2.0 * known.offset_sd_s[1]) << terms;
    std::printf(
        "%d parameters: bound %.5f ms, calibration free %.5f ms (control points at 1e-5 px) and %.5f ms "
        "(0.5 px)\n",
        11 + terms, 1e3 * known.offset_sd_s[1], 1e3 * precise.offset_sd_s[1], 1e3 * noisy.offset_sd_s[1]);
  }
  // Too few control points to fix a DLT: undetermined.
  BoundUnknowns few;
  few.calibration = BoundCalibration{{testing::ControlFrame(), {testing::ControlFrame()[0]}}, {0.1, 0.1}};
  EXPECT_FALSE(OffsetCramerRaoBound(testing::GymCameras(2), {0.05, 0.05}, 0, tracks, few).determined);
}

// The estimator's RMS error over trials against the bound. Its sampling
// spread over 40 trials is about 11%, so it may fall to 0.75x of the bound
// by chance; the method is not the maximum-likelihood estimator (splines
// smooth each camera alone), so it may stand above the bound, but within 3x
// (over 120 trials it stood at 1.03x).
TEST(OffsetBound, TheEstimatorStandsNearTheBound) {
  const auto dlts = testing::GymCameras(2);
  const auto motion = [](int m, double t) { return GiantCircleLandmark(m, t, false); };
  constexpr double kNoise = 0.3;
  constexpr int kTrials = 40;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pick(-0.2, 0.2);
  double sum_sq = 0.0, bound_sq = 0.0;
  for (int i = 0; i < kTrials; ++i) {
    const double offset = pick(rng);
    const std::vector<CameraData> cams = {
        testing::SampleCamera("cam1", dlts[0], motion,
                              {.duration_s = kDuration, .noise_px = kNoise, .seed = 300u + 2 * i}),
        testing::SampleCamera("cam2", dlts[1], motion,
                              {.duration_s = kDuration, .offset_s = offset, .noise_px = kNoise, .seed = 301u + 2 * i})};
    SyncOptions options;
    options.bootstrap_replicates = 0;
    const SyncResult r = FindOffsets(CamerasInMemory(cams), dlts, options);
    ASSERT_TRUE(r.ok) << r.message;
    sum_sq += std::pow(r.cameras[1].offset_s - offset, 2);
    const OffsetBound bound = OffsetCramerRaoBound(dlts, {kNoise, kNoise}, 0, AnalyticTracks({0.0, offset}, false));
    ASSERT_TRUE(bound.determined);
    bound_sq += bound.offset_sd_s[1] * bound.offset_sd_s[1];
  }
  const double rms = std::sqrt(sum_sq / kTrials), bound = std::sqrt(bound_sq / kTrials);
  std::printf("RMS error %.4f ms, bound %.4f ms, ratio %.2f\n", 1e3 * rms, 1e3 * bound, rms / bound);
  EXPECT_GT(rms, 0.75 * bound);
  EXPECT_LT(rms, 3.0 * bound);
}

}  // namespace
}  // namespace dltsync
