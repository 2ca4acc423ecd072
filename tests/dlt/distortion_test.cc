// The 12- and 16-parameter DLTs: the correction model, its inverse, and
// calibration from points seen through the renderer's lens distortion.
#include <gtest/gtest.h>

#include <random>

#include "dltsync/core/random_draws.h"
#include "dltsync/dlt/calibrate.h"
#include "dltsync/dlt/reconstruct.h"
#include "dltsync/io/dlt_csv.h"
#include "dltsync/io/interop.h"
#include "dltsync/synth/scene.h"
#include "synthetic_motion.h"

namespace dltsync {
namespace {

// A 16-parameter DLT with sizeable terms of every kind (about 40 px of
// correction at the corners of a 1280 x 720 image).
Dlt SixteenParameterDlt() {
  Dlt dlt = testing::LookAtDlt({0.5, -9, 1.6}, {0, 0, 2.0}, 1000.0);
  dlt.distortion_terms = 5;
  dlt.D = {6e-8, 2e-14, -1e-20, 3e-6, -2e-6};
  return dlt;
}

// A lattice of control points filling the view of a camera 9 m away: 7 x 3 x 6.
std::vector<Eigen::Vector3d> Lattice() {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 6; ++k) p.emplace_back(-5.4 + 1.8 * i, -1.5 + 1.5 * j, -1.0 + 1.2 * k);
  return p;
}

// The renderer's camera (synth/scene.h: OpenCV's radial model, k1 and k2).
SynthCamera LensCamera(double k1, double k2) {
  SynthCamera camera;
  camera.position = {0.5, -9, 1.6};
  camera.look_at = {0, 0, 2.0};
  camera.focal_px = 1000.0;
  camera.k1 = k1;
  camera.k2 = k2;
  return camera;
}

std::vector<ControlPointObservation> Observe(const SynthCamera& camera, double noise_px, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_px);
  std::vector<ControlPointObservation> obs;
  const std::vector<Eigen::Vector3d> points = Lattice();
  for (size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector2d uv;
    if (!camera.Project(points[i], &uv) || uv.x() < 0 || uv.y() < 0 || uv.x() > camera.width - 1 ||
        uv.y() > camera.height - 1)
      continue;
    obs.push_back({"p" + std::to_string(i), points[i], uv + DrawVector2(noise, rng)});
  }
  return obs;
}

TEST(DltDistortion, ProjectInvertsUndistort) {
  const Dlt dlt = SixteenParameterDlt();
  for (const Eigen::Vector3d& x : Lattice()) {
    const Eigen::Vector2d observed = dlt.Project(x);
    EXPECT_LT((dlt.Undistort(observed) - dlt.ProjectIdeal(x)).norm(), 1e-9);
  }
  // The correction is sizeable, so the test means something.
  EXPECT_GT((dlt.Project({5.4, 1.5, 5.0}) - dlt.ProjectIdeal({5.4, 1.5, 5.0})).norm(), 10.0);
}

TEST(DltDistortion, CorrectionJacobianMatchesFiniteDifferences) {
  const Dlt dlt = SixteenParameterDlt();
  const double u = 1100.0, v = 90.0, h = 1e-4;
  double du, dv, j[4];
  DltDistortionCorrection(dlt.L.data(), dlt.D.data(), 5, u, v, &du, &dv, j);
  double a, b, c, d;
  DltDistortionCorrection(dlt.L.data(), dlt.D.data(), 5, u + h, v, &a, &b);
  DltDistortionCorrection(dlt.L.data(), dlt.D.data(), 5, u - h, v, &c, &d);
  EXPECT_NEAR(j[0], (a - c) / (2 * h), 1e-7);
  EXPECT_NEAR(j[2], (b - d) / (2 * h), 1e-7);
  DltDistortionCorrection(dlt.L.data(), dlt.D.data(), 5, u, v + h, &a, &b);
  DltDistortionCorrection(dlt.L.data(), dlt.D.data(), 5, u, v - h, &c, &d);
  EXPECT_NEAR(j[1], (a - c) / (2 * h), 1e-7);
  EXPECT_NEAR(j[3], (b - d) / (2 * h), 1e-7);
}

TEST(DltDistortion, DistortionCentreIsThePrincipalPoint) {
  const Dlt dlt = SixteenParameterDlt();
  const Eigen::Vector2d centre = dlt.PrincipalPoint();
  EXPECT_NEAR(centre.x(), 639.5, 1e-9);
  EXPECT_NEAR(centre.y(), 359.5, 1e-9);
  EXPECT_LT((dlt.Undistort(centre) - centre).norm(), 1e-12);
}

TEST(DltDistortion, SixteenParametersRecoveredFromNoiselessPoints) {
  const Dlt truth = SixteenParameterDlt();
  std::vector<ControlPointObservation> obs;
  for (const Eigen::Vector3d& x : Lattice()) obs.push_back({"p" + std::to_string(obs.size()), x, truth.Project(x)});
  CalibrateOptions options;
  options.parameters = 16;
  const DltCalibration cal = CalibrateDlt(obs, options);
  ASSERT_TRUE(cal.ok()) << cal.message;
  EXPECT_EQ(cal.dlt.distortion_terms, 5);
  EXPECT_LT(cal.rms_reprojection_px, 1e-6);
  for (const Eigen::Vector3d& x : Lattice()) EXPECT_LT((cal.dlt.Project(x) - truth.Project(x)).norm(), 1e-5);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(cal.dlt.D[k], truth.D[k], 1e-5 * std::abs(truth.D[k])) << "L" << 12 + k;
}

TEST(DltDistortion, TwelveParametersRecoveredFromNoiselessPoints) {
  Dlt truth = SixteenParameterDlt();
  truth.distortion_terms = 1;
  truth.D = {-5e-8, 0, 0, 0, 0};
  std::vector<ControlPointObservation> obs;
  for (const Eigen::Vector3d& x : Lattice()) obs.push_back({"p" + std::to_string(obs.size()), x, truth.Project(x)});
  CalibrateOptions options;
  options.parameters = 12;
  const DltCalibration cal = CalibrateDlt(obs, options);
  ASSERT_TRUE(cal.ok()) << cal.message;
  EXPECT_LT(cal.rms_reprojection_px, 1e-6);
  EXPECT_NEAR(cal.dlt.D[0], truth.D[0], 1e-6 * std::abs(truth.D[0]));
}

// The renderer's lens (k1, k2 on normalised coordinates, forward) is not the
// DLT's model (a polynomial correction of observed pixels), so the richer
// DLTs approximate it; with enough terms the approximation is below noise.
struct LensCase {
  double k1, k2;
  int model;  // the DLT that should reach the noise level
};
class RendererLens : public ::testing::TestWithParam<LensCase> {};

TEST_P(RendererLens, RicherDltReachesTheNoiseWhereElevenLeavesASystematicError) {
  const LensCase lens = GetParam();
  const double noise = 0.2;
  const std::vector<ControlPointObservation> obs = Observe(LensCamera(lens.k1, lens.k2), noise, 7);
  ASSERT_GT(obs.size(), 60u);
  const std::vector<DltModelAssessment> models = AssessDltModels(obs);
  const auto& m11 = models[0];
  const auto& fit = models[lens.model == 12 ? 1 : 2];
  ASSERT_TRUE(m11.calibration.ok() && fit.calibration.ok());
  // The expected RMS of pure noise after the fit: 2 coordinates of sigma,
  // 2n equations less the model's unknowns.
  const double n = static_cast<double>(obs.size());
  const double noise_rms = noise * std::sqrt(2.0 * (2 * n - lens.model) / (2 * n));
  EXPECT_GT(m11.calibration.rms_reprojection_px, 5 * noise_rms) << "11 parameters leave the lens's systematic error";
  EXPECT_LT(fit.calibration.rms_reprojection_px, 1.15 * noise_rms);
  EXPECT_LT(fit.rms_held_out_px, 1.3 * noise * std::sqrt(2.0));
  EXPECT_GE(RecommendDltModel(models), lens.model);
  std::printf("k1 %.2f k2 %.2f: reprojection RMS 11: %.3f, 12: %.3f, 16: %.3f px; held out %.3f, %.3f, %.3f px\n",
              lens.k1, lens.k2, models[0].calibration.rms_reprojection_px, models[1].calibration.rms_reprojection_px,
              models[2].calibration.rms_reprojection_px, models[0].rms_held_out_px, models[1].rms_held_out_px,
              models[2].rms_held_out_px);
}

INSTANTIATE_TEST_SUITE_P(Lenses, RendererLens,
                         ::testing::Values(LensCase{-0.04, 0.0, 12}, LensCase{-0.2, 0.05, 16},
                                           LensCase{0.12, -0.03, 16}));

TEST(DltDistortion, WithoutDistortionTheHeldOutErrorPrefersEleven) {
  const std::vector<ControlPointObservation> obs = Observe(LensCamera(0.0, 0.0), 0.3, 11);
  const std::vector<DltModelAssessment> models = AssessDltModels(obs);
  EXPECT_EQ(RecommendDltModel(models), 11);
  // More terms always fit at least as well; they must not predict better.
  EXPECT_LE(models[2].calibration.rms_reprojection_px, models[0].calibration.rms_reprojection_px);
}

TEST(DltDistortion, ReconstructionUndistortsObservations) {
  SynthCamera a = LensCamera(-0.2, 0.05), b = LensCamera(-0.2, 0.05);
  b.position = {7, -6, 1.4};
  std::vector<Dlt> dlts;
  for (const SynthCamera* camera : {&a, &b}) {
    CalibrateOptions options;
    options.parameters = 16;
    const DltCalibration cal = CalibrateDlt(Observe(*camera, 0.0, 1), options);
    ASSERT_TRUE(cal.ok()) << cal.message;
    dlts.push_back(cal.dlt);
  }
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.3, 0.2, 2.5), Eigen::Vector3d(-2.0, 0.5, 0.5)}) {
    Eigen::Vector2d ua, ub;
    ASSERT_TRUE(a.Project(x, &ua) && b.Project(x, &ub));
    const CameraObservation obs[2] = {{&dlts[0], ua.x(), ua.y()}, {&dlts[1], ub.x(), ub.y()}};
    const PointReconstruction r = ReconstructPoint(obs);
    ASSERT_TRUE(r.ok);
    EXPECT_LT((r.point_in_world - x).norm(), 1e-3) << "within a millimetre, the model's approximation of the lens";
  }
}

TEST(DltCsv, TwelveAndSixteenLinesRoundTrip) {
  Dlt twelve = SixteenParameterDlt();
  twelve.distortion_terms = 1;
  twelve.D = {-5e-8, 0, 0, 0, 0};
  const Dlt sixteen = SixteenParameterDlt();
  for (const std::vector<Dlt>& dlts : {std::vector<Dlt>{twelve, twelve}, std::vector<Dlt>{sixteen, twelve}}) {
    const std::string path = ::testing::TempDir() + "/dlt_distortion.csv";
    FILE* f = std::fopen(path.c_str(), "w");
    const std::string text = FormatDltCsv(dlts);
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
    std::vector<Dlt> back;
    std::string error;
    ASSERT_TRUE(ReadDltCsv(path, &back, &error)) << error;
    ASSERT_EQ(back.size(), 2u);
    const int lines = dlts[0].distortion_terms == 5 ? 16 : 12;
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), lines);
    for (size_t c = 0; c < 2; ++c)
      for (const Eigen::Vector3d& x : Lattice()) EXPECT_LT((back[c].Project(x) - dlts[c].Project(x)).norm(), 1e-9);
  }
}

TEST(DltCsv, OtherLineCountsAreRefused) {
  const std::string path = ::testing::TempDir() + "/dlt_13.csv";
  FILE* f = std::fopen(path.c_str(), "w");
  for (int i = 0; i < 13; ++i) std::fprintf(f, "1.0\n");
  std::fclose(f);
  std::vector<Dlt> dlts;
  std::string error;
  EXPECT_FALSE(ReadDltCsv(path, &dlts, &error));
  EXPECT_NE(error.find("found 13"), std::string::npos) << error;
}

TEST(DltDistortion, DltdvConventionKeepsTheDistortedProjection) {
  const Dlt ours = SixteenParameterDlt();
  const double height = 720;
  const Dlt theirs = DltToDltdv(ours, height);
  for (const Eigen::Vector3d& x : Lattice()) {
    const Eigen::Vector2d uv = ours.Project(x), xy = theirs.Project(x);
    EXPECT_NEAR(xy.x(), uv.x() + 1.0, 1e-8);
    EXPECT_NEAR(xy.y(), height - uv.y(), 1e-8);
  }
  const Dlt back = DltFromDltdv(theirs, height);
  for (int k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(back.D[k], ours.D[k]);
}

}  // namespace
}  // namespace dltsync
