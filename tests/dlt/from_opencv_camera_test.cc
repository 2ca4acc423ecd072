// OpenCV camera models (Pose2Sim's Calib.toml, caliscope's camera_array.toml)
// as DLTs: the pinhole part exact (against the 11 coefficients the data set
// ships, and against cv::projectPoints), the distortion followed to the
// stated fit error; and the files' mistakes named.
#include "dltsync/dlt/from_opencv_camera.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>

#include "dltsync/io/camera_toml.h"
#include "dltsync/io/dlt_csv.h"

namespace dltsync {
namespace {

const std::string kRealData = std::string(DLTSYNC_TEST_DATA_DIR) + "/realdata/";

// OpenCV's own projection of point_in_world: the reference for ours.
Eigen::Vector2d OpenCvProject(const OpenCvCamera& c, const Eigen::Vector3d& point_in_world) {
  cv::Mat r(3, 3, CV_64F), rvec, t(3, 1, CV_64F), k(3, 3, CV_64F), d(1, 5, CV_64F);
  for (int i = 0; i < 3; ++i) {
    t.at<double>(i) = c.cam_from_world_translation[i];
    for (int j = 0; j < 3; ++j)
      r.at<double>(i, j) = c.cam_from_world_rotation(i, j), k.at<double>(i, j) = c.camera_matrix(i, j);
  }
  for (int i = 0; i < 5; ++i) d.at<double>(i) = c.distortion[i];
  cv::Rodrigues(r, rvec);
  std::vector<cv::Point3d> in{{point_in_world.x(), point_in_world.y(), point_in_world.z()}};
  std::vector<cv::Point2d> out;
  cv::projectPoints(in, rvec, t, k, d, out);
  return {out[0].x, out[0].y};
}

// Points in front of the camera whose images spread over the whole frame.
std::vector<Eigen::Vector3d> PointsAcrossTheImage(const OpenCvCamera& c, double depth) {
  std::vector<Eigen::Vector3d> points;
  const Eigen::Matrix3d k_inv = c.camera_matrix.inverse();
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j <= 10; ++j) {
      const Eigen::Vector3d ray =
          k_inv * Eigen::Vector3d(c.width_px * (0.04 + 0.092 * i), c.height_px * (0.04 + 0.092 * j), 1);
      // Undistorted rays over the image land roughly over it when distorted.
      const Eigen::Vector3d in_camera = depth * ray;
      points.push_back(c.cam_from_world_rotation.transpose() * (in_camera - c.cam_from_world_translation));
    }
  return points;
}

TEST(DltFromOpenCvCamera, Pose2SimCalibTomlGivesTheDataSetsOwnDlts) {
  const std::string dir = kRealData + "pose2sim/S00_BalancingTrial/";
  std::vector<OpenCvCamera> cameras;
  std::vector<Dlt> shipped;
  std::string error;
  ASSERT_TRUE(ReadCameraToml(dir + "Calib.toml", &cameras, &error)) << error;
  ASSERT_TRUE(ReadDltCsv(dir + "dlt.csv", &shipped, &error)) << error;
  ASSERT_EQ(cameras.size(), 4u);
  ASSERT_EQ(shipped.size(), 4u);
  for (size_t i = 0; i < cameras.size(); ++i) {
    EXPECT_EQ(cameras[i].name, "cam_0" + std::to_string(i + 1));
    EXPECT_EQ(cameras[i].width_px, 1088);
    EXPECT_EQ(cameras[i].height_px, 1920);
    DistortionFitReport fit;
    const Dlt dlt = DltFromOpenCvCamera(cameras[i], &fit);
    for (int k = 0; k < 11; ++k) EXPECT_NEAR(dlt.L[k], shipped[i].L[k], 1e-6 * std::abs(shipped[i].L[k]) + 1e-9) << k;
    EXPECT_EQ(dlt.distortion_terms, 5);  // k1 about -7e-4: small, but there
    EXPECT_EQ(fit.samples, 1600);        // the whole 40 x 40 grid
    EXPECT_LT(fit.max_px, 0.01);
    for (const Eigen::Vector3d& p : PointsAcrossTheImage(cameras[i], 3.0))
      EXPECT_LT((dlt.Project(p) - OpenCvProject(cameras[i], p)).norm(), 0.01);
  }
}

// caliscope's webcams have strong distortion (cam 0: k1 = -0.33): the
// 16-parameter DLT follows it to its stated fit error, which is printed.
TEST(DltFromOpenCvCamera, CaliscopeDistortionIsFollowedToTheStatedError) {
  std::vector<OpenCvCamera> cameras;
  std::string error;
  ASSERT_TRUE(ReadCameraToml(kRealData + "caliscope/post_optimization/camera_array.toml", &cameras, &error)) << error;
  ASSERT_EQ(cameras.size(), 4u);
  for (size_t i = 0; i < cameras.size(); ++i) {
    EXPECT_EQ(cameras[i].name, std::to_string(i));
    DistortionFitReport fit;
    const Dlt dlt = DltFromOpenCvCamera(cameras[i], &fit);
    double worst = 0.0, sum_sq = 0.0, sum_sq_uncorrected = 0.0;
    int n = 0;
    for (const Eigen::Vector3d& p : PointsAcrossTheImage(cameras[i], 1.5)) {
      const Eigen::Vector2d reference = OpenCvProject(cameras[i], p);
      EXPECT_LT((cameras[i].Project(p) - reference).norm(), 1e-6);  // our statement of OpenCV's model
      if (reference.x() < 0 || reference.y() < 0 || reference.x() > cameras[i].width_px - 1 ||
          reference.y() > cameras[i].height_px - 1)
        continue;
      // The DLT's correction maps OpenCV's observed position to the ideal one.
      const double e = (dlt.Undistort(reference) - dlt.ProjectIdeal(p)).norm();
      worst = std::max(worst, e);
      sum_sq += e * e;
      sum_sq_uncorrected += (reference - dlt.ProjectIdeal(p)).squaredNorm();
      ++n;
    }
    const double rms = std::sqrt(sum_sq / n), rms_uncorrected = std::sqrt(sum_sq_uncorrected / n);
    std::printf(
        "caliscope cam %zu: k1 %+.3f; DLT distortion fit %.3f px RMS, %.3f px max over %d grid samples; on %d "
        "points: %.3f px RMS (%.3f max), against %.2f px with no distortion terms\n",
        i, cameras[i].distortion[0], fit.rms_px, fit.max_px, fit.samples, n, rms, worst, rms_uncorrected);
    EXPECT_GT(n, 60);
    EXPECT_LE(worst, fit.max_px + 1e-6);
    EXPECT_LT(rms, 0.25 * rms_uncorrected);  // the terms take out most of the lens's distortion
  }
}

TEST(ReadCameraToml, MistakesNameTheCameraAndTheKey) {
  const auto dir = std::filesystem::temp_directory_path() / "dltsync_camera_toml";
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& text) {
    std::ofstream((dir / "c.toml").string()) << text;
    return (dir / "c.toml").string();
  };
  std::vector<OpenCvCamera> cameras;
  std::string error;
  EXPECT_FALSE(ReadCameraToml(write("[cam_01\nname = 1"), &cameras, &error));
  EXPECT_NE(error.find("not a TOML file"), std::string::npos) << error;
  EXPECT_FALSE(ReadCameraToml(write("[metadata]\nerror = 0.0\n"), &cameras, &error));
  EXPECT_NE(error.find("no camera"), std::string::npos) << error;
  EXPECT_FALSE(ReadCameraToml(write("[cam_01]\nsize = [10, 10]\nmatrix = [[1,0,5],[0,1,5],[0,0,1]]\n"
                                    "distortions = [0,0,0,0]\nrotation = [0,0,0]\n"),
                              &cameras, &error));
  EXPECT_NE(error.find("camera cam_01: missing or malformed 'translation'"), std::string::npos) << error;
  EXPECT_FALSE(ReadCameraToml(write("[cam_01]\nsize = [10, 10]\nmatrix = [[1,0,5],[0,1,5],[0,0,1]]\n"
                                    "distortions = [0,0,0,0]\nrotation = [0,0,0]\ntranslation = [0,0,1]\n"
                                    "fisheye = true\n"),
                              &cameras, &error));
  EXPECT_NE(error.find("fisheye"), std::string::npos) << error;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dltsync
