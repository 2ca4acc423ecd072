// The Cramer-Rao bound on the offset (sync/offset_bound.h) against the
// estimator it bounds: on analytic giant circles with Gaussian pixel noise,
// the spread of FindOffsets' errors over many trials stands at or above the
// bound and within a small factor of it; the bound scales with the noise,
// grows without motion into "undetermined", and shrinks as cameras are added.
#include "dltsync/sync/offset_bound.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dltsync/core/camera_source.h"
#include "dltsync/sync/offset_search.h"
#include "synthetic_motion.h"

namespace dltsync {
namespace {

using testing::GiantCircleLandmark;

constexpr double kFps = 50.0;
constexpr double kDuration = 4.0;

// Every landmark seen by every camera at every frame; camera c's frame f is
// the reference instant f / fps + offsets[c].
std::vector<BoundTrack> AnalyticTracks(const std::vector<double>& offsets, bool still) {
  std::vector<BoundTrack> tracks(testing::kNumLandmarks);
  const int frames = static_cast<int>(std::round(kDuration * kFps));
  for (int m = 0; m < testing::kNumLandmarks; ++m) {
    BoundTrack& track = tracks[m];
    track.seen_at_s.resize(offsets.size());
    for (int f = 0; f < frames; ++f) {
      const double t = f / kFps;
      track.ref_times_s.push_back(t);
      track.positions.push_back(GiantCircleLandmark(m, still ? 0.0 : t, false));
      for (size_t c = 1; c < offsets.size(); ++c)
        if (t + offsets[c] > 0.05 && t + offsets[c] < kDuration - 0.1) track.seen_at_s[c].push_back(t + offsets[c]);
    }
  }
  return tracks;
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
