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
  ASSERT_TRUE(ReadXyptsCsv(path.string(), XyptsConvention::kDltdv7, {720}, 50.0, &rows, &error)) << error;
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].size(), 3u);  // wrist missing in cam1's first frame
  EXPECT_EQ(rows[1].size(), 4u);
  const DigitisedRow& r = rows[0][0];
  EXPECT_EQ(r.marker, "pt1");
  EXPECT_DOUBLE_EQ(r.u_px, 100.0);
  EXPECT_DOUBLE_EQ(r.v_px, 100.0);
  EXPECT_DOUBLE_EQ(rows[1].back().time_s, 0.02);
  EXPECT_FALSE(ReadXyptsCsv(path.string(), XyptsConvention::kDltdv7, {720, 720, 720}, 50.0, &rows, &error));
  std::ofstream(path) << "frame,x\n1,2\n";
  EXPECT_FALSE(ReadXyptsCsv(path.string(), XyptsConvention::kDltdv7, {720}, 50.0, &rows, &error));
  EXPECT_NE(error.find("_cam<N>_X"), std::string::npos) << error;
  // Found by the xypts fuzzer: a camera number too large for an int threw
  // out of std::stoi, and camera 0 indexed before the first camera.
  for (const char* header : {"pt1_cam155555555555555_X,pt1_cam155555555555555_Y\n", "pt1_cam0_X,pt1_cam0_Y\n"}) {
    std::ofstream(path) << header << "1,2\n";
    EXPECT_FALSE(ReadXyptsCsv(path.string(), XyptsConvention::kDltdv7, {720}, 50.0, &rows, &error)) << header;
    EXPECT_NE(error.find("numbered 1 to"), std::string::npos) << error;
  }
  std::filesystem::remove(path);
}

// Each tool's xypts, built the way its code fills it, reads back to the
// truth: DLTdv8 (dvButtonDown.m: point-major columns, x at 2 cam - 1 +
// 2 ncams (pt - 1), MATLAB's 1-based image axes, frames as decoded), DLTdv
// 5-7 (the same layout, frames flipped by flipud: y = H - v) and Argus
// (argus-click's fill_common_dictionary: <track>_cam_<N>_x columns, camera
// by camera, written by pandas with empty cells for NaN; y = H - v, x the
// column, as Argus's DLCbatch.py converts). Then our own export of the same
// rows reads back, and a DLT converted to each convention projects there.
TEST(Xypts, EachToolsLayoutReadsBackToTheTruth) {
  constexpr int kCams = 2, kPoints = 3, kFrames = 6;
  constexpr double kHeight = 720;
  const auto truth = [](int cam, int pt, int frame) {
    return Eigen::Vector2d(100.25 + 40 * pt + 3 * frame + 7 * cam, 200.5 + 30 * pt - 2 * frame + 11 * cam);
  };
  const auto seen = [](int cam, int pt, int frame) { return (cam + pt + frame) % 5 != 0; };
  const auto value = [](double v) { return std::to_string(v); };
  std::map<XyptsConvention, std::string> files;
  for (XyptsConvention tool : {XyptsConvention::kDltdv8, XyptsConvention::kDltdv7}) {
    std::vector<std::string> header(2 * kCams * kPoints);
    for (int pt = 1; pt <= kPoints; ++pt)
      for (int cam = 1; cam <= kCams; ++cam) {
        header[cam * 2 - 1 + (pt - 1) * 2 * kCams - 1] =
            "pt" + std::to_string(pt) + "_cam" + std::to_string(cam) + "_X";
        header[cam * 2 + (pt - 1) * 2 * kCams - 1] = "pt" + std::to_string(pt) + "_cam" + std::to_string(cam) + "_Y";
      }
    std::string text;
    for (const auto& h : header) text += (text.empty() ? "" : ",") + h;
    text += "\n";
    for (int f = 0; f < kFrames; ++f) {
      std::vector<std::string> row(header.size(), "NaN");
      for (int pt = 1; pt <= kPoints; ++pt)
        for (int cam = 1; cam <= kCams; ++cam) {
          if (!seen(cam, pt, f)) continue;
          const Eigen::Vector2d uv = truth(cam, pt, f);
          const double y = tool == XyptsConvention::kDltdv8 ? uv.y() + 1 : kHeight - uv.y();
          row[cam * 2 - 1 + (pt - 1) * 2 * kCams - 1] = value(uv.x() + 1);
          row[cam * 2 + (pt - 1) * 2 * kCams - 1] = value(y);
        }
      for (size_t k = 0; k < row.size(); ++k) text += (k ? "," : "") + row[k];
      text += "\n";
    }
    files[tool] = text;
  }
  std::string argus;
  for (int cam = 1; cam <= kCams; ++cam)
    for (int pt = 1; pt <= kPoints; ++pt)
      for (const char* axis : {"x", "y"})
        argus += (argus.empty() ? "" : ",") + ("pt" + std::to_string(pt)) + "_cam_" + std::to_string(cam) + "_" + axis;
  argus += "\n";
  for (int f = 0; f < kFrames; ++f) {
    std::string line;
    for (int cam = 1; cam <= kCams; ++cam)
      for (int pt = 1; pt <= kPoints; ++pt) {
        const Eigen::Vector2d uv = truth(cam, pt, f);
        const bool s = seen(cam, pt, f);
        line += (line.empty() ? "" : ",") + (s ? value(uv.x()) : "") + "," + (s ? value(kHeight - uv.y()) : "");
      }
    argus += line + "\n";
  }
  files[XyptsConvention::kArgus] = argus;
  const auto path = std::filesystem::temp_directory_path() / "dltsync_tool_xypts.csv";
  const auto read_back = [&](XyptsConvention tool, const std::string& text, double tolerance) {
    std::ofstream(path) << text;
    std::vector<std::vector<DigitisedRow>> rows;
    std::string error;
    EXPECT_TRUE(ReadXyptsCsv(path.string(), tool, {kHeight}, 50.0, &rows, &error)) << error;
    EXPECT_EQ(rows.size(), size_t{kCams});
    int n = 0;
    for (int cam = 1; cam <= kCams; ++cam)
      for (const DigitisedRow& r : rows[cam - 1]) {
        const int pt = std::stoi(r.marker.substr(2));
        EXPECT_TRUE(seen(cam, pt, r.frame));
        EXPECT_NEAR(r.u_px, truth(cam, pt, r.frame).x(), tolerance);
        EXPECT_NEAR(r.v_px, truth(cam, pt, r.frame).y(), tolerance);
        ++n;
      }
    int expected = 0;
    for (int cam = 1; cam <= kCams; ++cam)
      for (int pt = 1; pt <= kPoints; ++pt)
        for (int f = 0; f < kFrames; ++f) expected += seen(cam, pt, f);
    EXPECT_EQ(n, expected);
    return rows;
  };
  for (const auto& [tool, text] : files) {
    const auto rows = read_back(tool, text, 1e-6);
    read_back(tool, FormatXyptsCsv(rows, tool, {kHeight}), 1e-4);  // ours, in the tool's layout
  }
  Dlt ours;  // at (0, -7, 0), looking along +y: u = 640 + 950 x / (y + 7), v = 360 - 950 z / (y + 7)
  ours.L = {950.0 / 7, 640.0 / 7, 0, 640, 0, 360.0 / 7, -950.0 / 7, 360, 0, 1.0 / 7, 0};
  const Eigen::Vector3d x(0.4, 0.7, 1.9);
  const Eigen::Vector2d uv = ours.Project(x);
  for (XyptsConvention tool : {XyptsConvention::kDltdv7, XyptsConvention::kDltdv8, XyptsConvention::kArgus}) {
    const PixelConvention c = ConventionOf(tool, kHeight);
    const Eigen::Vector2d theirs = DltToPixelConvention(ours, c).Project(x);
    EXPECT_NEAR(theirs.x(), uv.x() + c.x_shift, 1e-9);
    EXPECT_NEAR(theirs.y(), c.y_sign * uv.y() + c.y_origin, 1e-9);
    EXPECT_NEAR((DltFromPixelConvention(DltToPixelConvention(ours, c), c).Project(x) - uv).norm(), 0.0, 1e-9);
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
