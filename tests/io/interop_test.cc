#include "dltsync/io/interop.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "dltsync/io/uv_csv.h"

namespace dltsync {
namespace {

Dlt SomeDlt() {
  Dlt d;
  d.L = {1200.0, -30.0, 400.0, 640.0, 20.0, -1100.0, 300.0, 360.0, 0.01, 0.02, 0.05};
  return d;
}

TEST(Dltdv, ConversionMovesTheOriginAndRoundTrips) {
  const Dlt ours = SomeDlt();
  const double h = 720;
  const Dlt theirs = DltToDltdv(ours, h);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(-1, 2, 0.5)}) {
    const Eigen::Vector2d uv = ours.Project(p), xy = theirs.Project(p);
    EXPECT_NEAR(xy.x(), uv.x() + 1.0, 1e-9);
    EXPECT_NEAR(xy.y(), h - uv.y(), 1e-9);
  }
  const Dlt back = DltFromDltdv(theirs, h);
  for (int k = 0; k < 11; ++k) EXPECT_NEAR(back.L[k], ours.L[k], 1e-9 * std::abs(ours.L[k]) + 1e-12);
}

TEST(ReadXyptsCsv, TracksAndCamerasFromTheHeaderNaNsLeftOut) {
  const auto path = std::filesystem::temp_directory_path() / "dltsync_xypts.csv";
  std::ofstream(path)
      << "pt1_cam1_X,pt1_cam1_Y,pt1_cam2_X,pt1_cam2_Y,wrist_cam1_X,wrist_cam1_Y,wrist_cam2_X,wrist_cam2_Y\n"
         "101,620,201,600,NaN,NaN,50,60\n"
         "102,619,202,601,11,21,51,61\n";
  std::vector<std::vector<DigitisedRow>> rows;
  std::string error;
  ASSERT_TRUE(ReadXyptsCsv(path.string(), {720}, 50.0, &rows, &error)) << error;
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].size(), 3u);  // wrist missing in cam1's first frame
  EXPECT_EQ(rows[1].size(), 4u);
  const DigitisedRow& r = rows[0][0];
  EXPECT_EQ(r.marker, "pt1");
  EXPECT_DOUBLE_EQ(r.u_px, 100.0);
  EXPECT_DOUBLE_EQ(r.v_px, 100.0);
  EXPECT_DOUBLE_EQ(rows[1].back().time_s, 0.02);
  EXPECT_FALSE(ReadXyptsCsv(path.string(), {720, 720, 720}, 50.0, &rows, &error));
  std::ofstream(path) << "frame,x\n1,2\n";
  EXPECT_FALSE(ReadXyptsCsv(path.string(), {720}, 50.0, &rows, &error));
  EXPECT_NE(error.find("_cam<N>_X"), std::string::npos) << error;
  // Found by the xypts fuzzer: a camera number too large for an int threw
  // out of std::stoi, and camera 0 indexed before the first camera.
  for (const char* header : {"pt1_cam155555555555555_X,pt1_cam155555555555555_Y\n", "pt1_cam0_X,pt1_cam0_Y\n"}) {
    std::ofstream(path) << header << "1,2\n";
    EXPECT_FALSE(ReadXyptsCsv(path.string(), {720}, 50.0, &rows, &error)) << header;
    EXPECT_NE(error.find("numbered 1 to"), std::string::npos) << error;
  }
  std::filesystem::remove(path);
}

// Pose2Sim's own OpenPose files give exactly the interface CSV that the
// workplace's converter made from them (BODY_25B names, confidence >= 0.3),
// each keypoint's confidence as its weight (the converter's likelihood
// column); and the CSV written from them reads back with its weights.
TEST(ReadOpenPoseDirectory, Pose2SimKeypointsMatchTheConvertedCsv) {
  const std::string base = std::string(DLTSYNC_TEST_DATA_DIR) + "/realdata/pose2sim/S00_BalancingTrial/";
  std::vector<DigitisedRow> imported, converted;
  std::string error;
  ASSERT_TRUE(ReadOpenPoseDirectory(base + "pose-associated/cam01_json", 60.0, 0.3, Body25bNames(), &imported, &error))
      << error;
  UvCsvOptions likelihood;
  likelihood.weight_column = "likelihood";
  ASSERT_TRUE(ReadUvCsv(base + "cam1_uv.csv", likelihood, &converted, &error)) << error;
  std::map<std::pair<int, std::string>, DigitisedRow> expected;
  for (const auto& r : converted) expected[{r.frame, r.marker}] = r;
  EXPECT_EQ(imported.size(), converted.size());
  for (const auto& r : imported) {
    const auto it = expected.find({r.frame, r.marker});
    ASSERT_NE(it, expected.end()) << r.frame << " " << r.marker;
    const DigitisedRow& c = it->second;
    EXPECT_LT((Eigen::Vector2d(c.u_px, c.v_px) - Eigen::Vector2d(r.u_px, r.v_px)).norm(), 1e-3);  // 4 decimals
    EXPECT_NEAR(r.weight, c.weight, 1e-4);
    EXPECT_GE(r.weight, 0.3);
  }
  const std::string path = ::testing::TempDir() + "/weighted_uv.csv";
  std::ofstream(path) << FormatUvCsv(imported);
  std::vector<DigitisedRow> back;
  ASSERT_TRUE(ReadUvCsv(path, {}, &back, &error)) << error;
  ASSERT_EQ(back.size(), imported.size());
  for (size_t i = 0; i < back.size(); ++i) EXPECT_NEAR(back[i].weight, imported[i].weight, 1e-4);
}

}  // namespace
}  // namespace dltsync
