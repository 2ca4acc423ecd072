// Where a DLT puts its camera (dlt/camera_geometry.h), against cameras built
// from a known position, and the pairs that cannot triangulate.
#include "dltsync/dlt/camera_geometry.h"

#include <gtest/gtest.h>

#include "synthetic_motion.h"

namespace dltsync {
namespace {

TEST(CameraGeometry, CentreAndAxisAreWhereTheCameraWasPut) {
  const Eigen::Vector3d centre(7, -6, 1.4), target(0, 0, 2.0);
  const Dlt dlt = testing::LookAtDlt(centre, target);
  const std::optional<Eigen::Vector3d> found = CameraCentre(dlt);
  ASSERT_TRUE(found);
  EXPECT_LT((*found - centre).norm(), 1e-9);
  EXPECT_GT(PrincipalAxis(dlt).dot((target - centre).normalized()), 1.0 - 1e-9);
  // The gym's cameras all look at the bar.
  const std::optional<Eigen::Vector3d> look = WhereTheCamerasLook(testing::GymCameras(3));
  ASSERT_TRUE(look);
  EXPECT_LT((*look - target).norm(), 1e-6);
  EXPECT_NEAR(TriangulationAngleDeg({1, 0, 0}, {0, 1, 0}, {0, 0, 0}), 90.0, 1e-12);
}

TEST(CameraGeometry, CamerasThatCannotTriangulateAreNamed) {
  const std::vector<Dlt> gym = testing::GymCameras(2);
  std::string why;
  EXPECT_TRUE(CheckTriangulation(gym, {"cam1", "cam2"}, Eigen::Vector3d(0, 0, 2), &why)) << why;
  // One camera twice: the same place, whatever the scene.
  EXPECT_FALSE(CheckTriangulation({gym[0], gym[0]}, {"cam1", "cam2"}, std::nullopt, &why));
  EXPECT_NE(why.find("cam1 and cam2 see the scene from the same place"), std::string::npos) << why;
  // 10 cm apart, 9 m from the bar: 0.6 degrees.
  const Dlt beside = testing::LookAtDlt({0.6, -9, 1.6}, {0, 0, 2.0});
  EXPECT_FALSE(CheckTriangulation({gym[0], beside}, {"left", "right"}, Eigen::Vector3d(0, 0, 2), &why));
  EXPECT_NE(why.find("left and right see the scene from nearly the same place"), std::string::npos) << why;
  // A DLT that is not a camera.
  Dlt flat = gym[0];
  for (int k : {0, 1, 2, 4, 5, 6, 8, 9, 10}) flat.L[k] = 0.0;
  EXPECT_FALSE(CheckTriangulation({flat, gym[1]}, {"cam1", "cam2"}, std::nullopt, &why));
  EXPECT_NE(why.find("cam1: its DLT is not a camera"), std::string::npos) << why;
}

}  // namespace
}  // namespace dltsync
