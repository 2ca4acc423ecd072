#include "dltsync/dlt/calibrate.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "dltsync/core/random_draws.h"
#include "dltsync/dlt/reconstruct.h"
#include "dltsync/io/text_table.h"
#include "synthetic_motion.h"

namespace dltsync {
namespace {

// A frame of poles: 24 points over 6 x 3 x 2.5 m, not coplanar.
std::vector<Eigen::Vector3d> PoleFrame() {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 3; ++k) p.emplace_back(-3.0 + 2.0 * i, -1.5 + 3.0 * j, 0.3 + 1.1 * k);
  return p;
}

std::vector<ControlPointObservation> Observe(const Dlt& dlt, const std::vector<Eigen::Vector3d>& pts, double noise_px,
                                             std::uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_px);
  std::vector<ControlPointObservation> obs;
  for (size_t i = 0; i < pts.size(); ++i) {
    Eigen::Vector2d uv = dlt.Project(pts[i]);
    if (noise_px > 0) uv += DrawVector2(noise, rng);
    obs.push_back({"tag" + std::to_string(i), pts[i], uv});
  }
  return obs;
}

TEST(CalibrateDlt, RecoversKnownDltFromNoiselessPoints) {
  for (const Dlt& truth : testing::GymCameras(4)) {
    const DltCalibration cal = CalibrateDlt(Observe(truth, PoleFrame(), 0.0));
    ASSERT_TRUE(cal.ok()) << cal.message;
    for (int k = 0; k < 11; ++k) EXPECT_NEAR(cal.dlt.L[k], truth.L[k], 1e-6 * std::abs(truth.L[k]) + 1e-12) << k;
    EXPECT_LT(cal.rms_reprojection_px, 1e-6);
  }
}

TEST(CalibrateDlt, ReprojectionErrorMatchesPixelNoise) {
  const Dlt truth = testing::GymCameras(1)[0];
  const DltCalibration cal = CalibrateDlt(Observe(truth, PoleFrame(), 0.5, 3));
  ASSERT_TRUE(cal.ok());
  // 2 coordinates of 0.5 px; 48 equations less 11 unknowns.
  EXPECT_NEAR(cal.rms_reprojection_px, 0.5 * std::sqrt(2.0 * 37 / 48), 0.2);
  EXPECT_EQ(cal.reprojection_error_px.size(), PoleFrame().size());
}

TEST(CalibrateDlt, TooFewPointsAreRejected) {
  auto pts = PoleFrame();
  pts.resize(5);
  const DltCalibration cal = CalibrateDlt(Observe(testing::GymCameras(1)[0], pts, 0.0));
  EXPECT_EQ(cal.status, DltCalibration::Status::kTooFewPoints);
  EXPECT_FALSE(cal.message.empty());
}

TEST(CalibrateDlt, CoplanarPointsAreRejected) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) pts.emplace_back(i * 1.0, j * 1.0, 0.001 * ((i + j) % 2));  // 1 mm of relief
  const DltCalibration cal = CalibrateDlt(Observe(testing::GymCameras(1)[0], pts, 0.0));
  EXPECT_EQ(cal.status, DltCalibration::Status::kCoplanar);
}

TEST(CalibrateDlt, CollinearPointsAreRejected) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 8; ++i) pts.emplace_back(i * 0.5, 0.2 * i, 1.0 + 0.1 * i);
  const DltCalibration cal = CalibrateDlt(Observe(testing::GymCameras(1)[0], pts, 0.0));
  EXPECT_EQ(cal.status, DltCalibration::Status::kCollinear);
}

TEST(ComputeDltError, IsZeroForExactDataAndNoiseScaledOtherwise) {
  const auto dlts = testing::GymCameras(2);
  std::vector<std::vector<ControlPointObservation>> exact = {Observe(dlts[0], PoleFrame(), 0.0),
                                                             Observe(dlts[1], PoleFrame(), 0.0)};
  EXPECT_LT(ComputeDltError(dlts, exact).rms_error, 1e-9);
  EXPECT_EQ(ComputeDltError(dlts, exact).points_used, 24);
  std::vector<std::vector<ControlPointObservation>> noisy = {Observe(dlts[0], PoleFrame(), 1.0, 5),
                                                             Observe(dlts[1], PoleFrame(), 1.0, 6)};
  const double e = ComputeDltError(dlts, noisy).rms_error;
  // 1 px at 1400 px focal length and ~9 m is ~6 mm per axis.
  EXPECT_GT(e, 0.001);
  EXPECT_LT(e, 0.03);
}

TEST(ReconstructPoint, PlaneDistancesAreInObjectUnits) {
  const auto dlts = testing::GymCameras(2);
  const Eigen::Vector3d p(0.3, -0.2, 2.1);
  const Eigen::Vector2d a = dlts[0].Project(p), b = dlts[1].Project(p);
  const CameraObservation exact[2] = {{&dlts[0], a.x(), a.y()}, {&dlts[1], b.x(), b.y()}};
  const PointReconstruction r = ReconstructPoint(exact);
  ASSERT_TRUE(r.ok);
  EXPECT_LT((r.point_in_world - p).norm(), 1e-9);
  EXPECT_LT(r.rms_distance, 1e-9);
  ASSERT_EQ(r.plane_distances.size(), 4u);
  // Move one image point off the epipolar line: the planes no longer meet,
  // and for small moves r grows in proportion (the planes are distances).
  const CameraObservation off[2] = {{&dlts[0], a.x(), a.y() + 2}, {&dlts[1], b.x(), b.y()}};
  const CameraObservation off2[2] = {{&dlts[0], a.x(), a.y() + 4}, {&dlts[1], b.x(), b.y()}};
  const PointReconstruction q = ReconstructPoint(off), q2 = ReconstructPoint(off2);
  ASSERT_TRUE(q.ok && q2.ok);
  EXPECT_GT(q.rms_distance, 1e-4);
  EXPECT_NEAR(q2.rms_distance / q.rms_distance, 2.0, 0.01);
  const CameraObservation one[1] = {{&dlts[0], a.x(), a.y()}};
  EXPECT_FALSE(ReconstructPoint(one).ok);
}

// The cube of the dltx project: 8 hand-digitised corners in 4 photos; the
// peer's normalised DLT reprojects with 2.580, 3.042, 6.168, 2.792 px and its
// coefficients reconstruct the corners, by normalised planes, to 0.1132 cm.
TEST(CalibrateDlt, CubeDataNoWorseThanThePeerImplementation) {
  const std::string dir = std::string(DLTSYNC_TEST_DATA_DIR) + "/realdata/dlt_cube/";
  std::vector<TextRow> xyz_rows;
  std::string error;
  ASSERT_TRUE(ReadTextTable(dir + "cube_xyz.csv", &xyz_rows, &error)) << error;
  std::vector<Eigen::Vector3d> xyz;
  for (size_t i = 1; i < xyz_rows.size(); ++i)
    xyz.emplace_back(std::stod(xyz_rows[i].fields[1]), std::stod(xyz_rows[i].fields[2]),
                     std::stod(xyz_rows[i].fields[3]));
  const double peer_rms_px[4] = {2.580, 3.042, 6.168, 2.792};
  std::vector<Dlt> dlts;
  std::vector<std::vector<ControlPointObservation>> observations;
  for (int c = 0; c < 4; ++c) {
    std::vector<TextRow> uv_rows;
    ASSERT_TRUE(ReadTextTable(dir + "cube_uv_cam" + std::to_string(c + 1) + ".csv", &uv_rows, &error)) << error;
    std::vector<ControlPointObservation> obs;
    for (size_t i = 1; i < uv_rows.size(); ++i)
      obs.push_back(
          {uv_rows[i].fields[0], xyz[i - 1], {std::stod(uv_rows[i].fields[1]), std::stod(uv_rows[i].fields[2])}});
    const DltCalibration cal = CalibrateDlt(obs);
    ASSERT_TRUE(cal.ok()) << cal.message;
    EXPECT_LE(cal.rms_reprojection_px, peer_rms_px[c] * 1.001) << "camera " << c + 1;
    dlts.push_back(cal.dlt);
    observations.push_back(obs);
  }
  const DltErrorReport e = ComputeDltError(dlts, observations);
  EXPECT_EQ(e.points_used, 8);
  // The peer's figure is a mean distance (its RMS is 0.1193 cm). The two
  // linear DLTs differ in their constraint; ours comes within 0.1% of it.
  double mean_cm = 0.0;
  for (const auto& [name, d] : e.error_per_point) mean_cm += d / 8;
  EXPECT_LE(mean_cm, 0.1132 * 1.005);
  EXPECT_LE(e.rms_error, 0.11934 * 1.005);
}

}  // namespace
}  // namespace dltsync
