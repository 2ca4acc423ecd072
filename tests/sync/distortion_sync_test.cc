// The offset search through lenses that distort: with the DLT that models
// the distortion (16 parameters), the offset is found as well as with
// distortion-free cameras; the search runs on undistorted positions because
// the DLT's planes undistort each observation (dlt/reconstruct.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "dltsync/core/camera_source.h"
#include "dltsync/core/random_draws.h"
#include "dltsync/dlt/calibrate.h"
#include "dltsync/sync/calibration_interval.h"
#include "dltsync/sync/calibration_refinement.h"
#include "dltsync/sync/offset_search.h"
#include "synthetic_motion.h"

namespace dltsync {
namespace {

using testing::GiantCircleLandmark;
using testing::SampleCamera;
using testing::Sampling;

// The gym cameras of synthetic_motion.h with the renderer's lens model.
std::vector<SynthCamera> LensCameras(double k1, double k2) {
  std::vector<SynthCamera> cameras(2);
  cameras[0].position = {0.5, -9, 1.6};
  cameras[1].position = {7, -6, 1.4};
  for (SynthCamera& c : cameras) {
    c.look_at = {0, 0, 2.0};
    c.focal_px = 1000.0;
    c.k1 = k1;
    c.k2 = k2;
  }
  return cameras;
}

// Control points filling both views: a lattice around the bar, seen with
// noise_px of noise per coordinate.
std::vector<ControlPointObservation> ControlLattice(const SynthCamera& camera, std::uint32_t seed,
                                                    double noise_px = 0.2) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_px);
  std::vector<ControlPointObservation> obs;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 6; ++k) {
        const Eigen::Vector3d x(-5.4 + 1.8 * i, -3.0 + 2.0 * j, -1.0 + 1.2 * k);
        Eigen::Vector2d uv;
        if (!camera.Project(x, &uv) || uv.x() < 0 || uv.y() < 0 || uv.x() > 1279 || uv.y() > 719) continue;
        obs.push_back({"p" + std::to_string(i * 24 + j * 6 + k), x, uv + DrawVector2(noise, rng)});
      }
  return obs;
}

Dlt Calibrate(const std::vector<ControlPointObservation>& obs, int parameters) {
  CalibrateOptions options;
  options.parameters = parameters;
  const DltCalibration cal = CalibrateDlt(obs, options);
  EXPECT_TRUE(cal.ok()) << cal.message;
  return cal.dlt;
}

// The giant-circle landmarks through camera c's lens, cam2 `offset_s` late.
CameraData LensCamera(const std::vector<SynthCamera>& cameras, size_t c, double offset_s, std::uint32_t seed,
                      double noise_px = 0.3, double duration_s = 10.0) {
  Sampling s{.duration_s = duration_s, .offset_s = c == 1 ? offset_s : 0.0, .noise_px = noise_px, .seed = seed};
  const SynthCamera& camera = cameras[c];
  return SampleCamera(
      "cam" + std::to_string(c + 1),
      [&camera](const Eigen::Vector3d& x) {
        Eigen::Vector2d uv;
        camera.Project(x, &uv);
        return uv;
      },
      [](int m, double t) { return GiantCircleLandmark(m, t, false); }, s);
}

// The absolute offset error, s, over a few seeds (mean).
double MeanOffsetError(double k1, double k2, int parameters) {
  const double truth = 0.37 / 50;
  const std::vector<SynthCamera> cameras = LensCameras(k1, k2);
  double sum = 0.0;
  const int seeds = 4;
  for (int seed = 1; seed <= seeds; ++seed) {
    std::vector<Dlt> dlts;
    std::vector<CameraData> data;
    for (size_t c = 0; c < 2; ++c) {
      dlts.push_back(Calibrate(ControlLattice(cameras[c], 100 * seed + c), parameters));
      data.push_back(LensCamera(cameras, c, truth, seed + 10 * c));
    }
    const SyncResult r = FindOffsets(CamerasInMemory(data), dlts, {});
    EXPECT_TRUE(r.ok) << r.message;
    if (!r.ok) return INFINITY;
    sum += std::abs(r.cameras[1].offset_s - truth);
  }
  return sum / seeds;
}

TEST(SyncWithDistortion, SixteenParameterDltFindsTheOffsetAsWellAsWithoutDistortion) {
  const double without = MeanOffsetError(0.0, 0.0, 11);
  const double with16 = MeanOffsetError(-0.2, 0.05, 16);
  const double with11 = MeanOffsetError(-0.2, 0.05, 11);
  std::printf(
      "mean |offset error| over 4 seeds: no distortion, 11 parameters %.4f ms; k1 -0.2 k2 0.05: "
      "16 parameters %.4f ms, 11 parameters %.4f ms\n",
      without * 1e3, with16 * 1e3, with11 * 1e3);
  EXPECT_LT(with16, 1.0 / 50 / 50) << "under 1/50 of a frame";
  EXPECT_LT(with16, 1.5 * without + 5e-6);
  EXPECT_GT(with11, 3 * with16) << "the 11-parameter DLT leaves the lens in the offset";
}

}  // namespace
}  // namespace dltsync

namespace dltsync {
namespace {

// The joint refinement (sync/calibration_refinement.h) of 16-parameter DLTs:
// kept, with a covariance, and an interval from it that covers the truth
// and is of the size of the noise's. The distortion terms' scales (px^-2 to
// px^-6) once made the covariance's rank test fail, so the refinement was
// never kept through a lens; and decomposed unscaled, the covariance's
// draws gave intervals of seconds. The control points' image error (0.5 px)
// is ten times the moving markers' (0.05 px), as with static tags' frozen
// biases against tracked ones: the markers then pin the DLTs down, and the
// refinement is kept.
TEST(SyncWithDistortion, RefinedSixteenParameterDltsKeepAnIntervalOfTheNoisesSize) {
  const double truth = 0.37 / 50;
  const std::vector<SynthCamera> cameras = LensCameras(-0.22, 0.05);
  std::vector<std::vector<ControlPointObservation>> control;
  std::vector<Dlt> dlts;
  std::vector<CameraData> data;
  for (size_t c = 0; c < 2; ++c) {
    control.push_back(ControlLattice(cameras[c], 500 + c, 0.5));
    dlts.push_back(Calibrate(control[c], 16));
    data.push_back(LensCamera(cameras, c, truth, 50 + c, 0.05, 4.0));
  }
  const CamerasInMemory source(data);
  SyncOptions options;
  const CalibrationUncertainty given{control, {}};
  const SyncResult found = FindOffsets(source, dlts, options, &given);
  ASSERT_TRUE(found.ok && found.determined) << found.message;
  const CalibrationRefinement r = RefineCalibration(source, dlts, control, found, options);
  std::printf("held-out DLT error %.5f -> %.5f m\n", r.report.held_out_before, r.report.held_out_after);
  ASSERT_TRUE(r.report.used) << r.report.reason;
  ASSERT_EQ(r.covariance.rows(), 2 * kDltCoefficients);
  const CalibrationUncertainty refined{control, r.covariance};
  const SyncResult again = FindOffsets(source, r.dlts, options, &refined);
  ASSERT_TRUE(again.ok && again.determined) << again.message;
  const CameraSync& before = found.cameras[1];
  const CameraSync& after = again.cameras[1];
  std::printf("error %+.4f ms [%+.4f, %+.4f] unrefined, %+.4f ms [%+.4f, %+.4f] refined; calibration share %.4f ms\n",
              1e3 * (before.offset_s - truth), 1e3 * (before.ci95_s[0] - truth), 1e3 * (before.ci95_s[1] - truth),
              1e3 * (after.offset_s - truth), 1e3 * (after.ci95_s[0] - truth), 1e3 * (after.ci95_s[1] - truth),
              1e3 * after.calibration_sigma_s);
  EXPECT_LE(after.ci95_s[0], truth);
  EXPECT_GE(after.ci95_s[1], truth);
  // No wider than the unrefined interval, which the control points' noise sets.
  EXPECT_LT(after.ci95_s[1] - after.ci95_s[0], before.ci95_s[1] - before.ci95_s[0]);
}

}  // namespace
}  // namespace dltsync
