// Reconstruction in windows of the reference (sync/trajectories.h), as run
// does it for a long recording, against the whole recording at once and
// against the analytic truth.
#include "dltsync/sync/trajectories.h"

#include <gtest/gtest.h>

#include "synthetic_motion.h"

namespace dltsync {
namespace {

using testing::GiantCircleLandmark;
using testing::GymCameras;
using testing::SampleCamera;

TEST(ReconstructTrajectories, InWindowsAsWhole) {
  const auto dlts = GymCameras(3);
  const std::vector<ClockMapping> mappings = {{0.0, 1.0}, {0.0123, 1.0}, {-0.4567, 1.0}};
  const auto motion = [](int m, double t) { return GiantCircleLandmark(m, t, false); };
  std::vector<CameraData> cams;
  for (int c = 0; c < 3; ++c)
    cams.push_back(SampleCamera("cam" + std::to_string(c + 1), dlts[c], motion,
                                {.offset_s = mappings[c].offset_s, .noise_px = 0.3, .seed = 21u + c}));
  // One window as long as the recording: the whole, read at once.
  std::vector<TrajectorySample> whole;
  std::string error;
  ASSERT_TRUE(ReconstructTrajectories(
      CamerasInMemory(cams), {}, dlts, mappings, 0, 10.0,
      [&](std::vector<TrajectorySample>&& w, std::string*) {
        EXPECT_TRUE(whole.empty()) << "one window";
        whole = std::move(w);
        return true;
      },
      &error))
      << error;
  ASSERT_FALSE(whole.empty());
  // Windows of 3 s of the 10 s reference: 4 windows, each handed on in order.
  std::vector<TrajectorySample> windowed;
  int windows = 0;
  ASSERT_TRUE(ReconstructTrajectories(
      CamerasInMemory(cams), {}, dlts, mappings, 0, 3.0,
      [&](std::vector<TrajectorySample>&& w, std::string*) {
        ++windows;
        EXPECT_TRUE(windowed.empty() || w.empty() || w.front().time_s > windowed.back().time_s);
        windowed.insert(windowed.end(), w.begin(), w.end());
        return true;
      },
      &error))
      << error;
  EXPECT_EQ(windows, 4);
  ASSERT_EQ(windowed.size(), whole.size());
  double sum_sq_difference = 0.0, sum_sq_whole = 0.0, sum_sq_windowed = 0.0;
  for (size_t i = 0; i < whole.size(); ++i) {
    ASSERT_EQ(windowed[i].time_s, whole[i].time_s);
    ASSERT_EQ(windowed[i].marker, whole[i].marker);
    EXPECT_EQ(windowed[i].cameras, whole[i].cameras);
    sum_sq_difference += (windowed[i].point_in_world - whole[i].point_in_world).squaredNorm();
    const Eigen::Vector3d truth = motion(std::stoi(whole[i].marker.substr(3)), whole[i].time_s);
    sum_sq_whole += (whole[i].point_in_world - truth).squaredNorm();
    sum_sq_windowed += (windowed[i].point_in_world - truth).squaredNorm();
  }
  const double rms_whole = std::sqrt(sum_sq_whole / whole.size());
  const double rms_windowed = std::sqrt(sum_sq_windowed / whole.size());
  const double rms_difference = std::sqrt(sum_sq_difference / whole.size());
  std::printf("3D error against the truth: %.3f mm whole, %.3f mm in windows; they differ by %.3f mm RMS\n",
              1e3 * rms_whole, 1e3 * rms_windowed, 1e3 * rms_difference);
  // Each window's runs choose their own smoothing (GCV over a shorter
  // stretch), so the points differ by a part of their noise; they are as
  // close to the truth.
  EXPECT_LT(rms_windowed, 1.05 * rms_whole);
  EXPECT_LT(rms_difference, 0.5 * rms_whole);
}

}  // namespace
}  // namespace dltsync
