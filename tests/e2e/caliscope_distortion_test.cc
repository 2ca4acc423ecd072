// The DLT with distortion on real webcams: caliscope's post_optimization
// session (tests/data/realdata/caliscope, BSD-2), whose cameras have k1 down
// to -0.33. Control points: the session's own 3D board corners
// (xyz_CHARUCO.csv, one point per corner per frame) with the raw detections
// (xy_CHARUCO.csv). Compared with the session's own camera model
// (camera_array.toml: K, OpenCV distortion, R, t) and with the 11-parameter
// DLT on the same raw points; then sync on the raw points with the DLTs.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <sstream>

#include "dltsync/core/camera_source.h"
#include "dltsync/dlt/calibrate.h"
#include "dltsync/io/text_table.h"
#include "dltsync/sync/offset_search.h"

namespace dltsync {
namespace {

const std::string kSession = std::string(DLTSYNC_TEST_DATA_DIR) + "/realdata/caliscope/post_optimization/";
constexpr int kCameras = 4;

// Every number in the text after "key =" on the line of camera `cam`'s section.
std::vector<double> TomlNumbers(int cam, const std::string& key) {
  std::ifstream in(kSession + "camera_array.toml");
  std::string line;
  bool in_section = false;
  while (std::getline(in, line)) {
    if (line.rfind("[cameras.", 0) == 0) in_section = line == "[cameras." + std::to_string(cam) + "]";
    if (!in_section || line.rfind(key + " =", 0) != 0) continue;
    for (char& ch : line)
      if (ch == '[' || ch == ']' || ch == ',' || ch == '=') ch = ' ';
    std::istringstream words(line.substr(key.size()));
    std::vector<double> numbers;
    for (double x; words >> x;) numbers.push_back(x);
    return numbers;
  }
  return {};
}

// The control points of each camera: (sync_index, corner) -> 3D and raw uv.
std::vector<std::vector<ControlPointObservation>> ControlPoints() {
  std::vector<TextRow> xyz_rows, xy_rows;
  std::string error;
  EXPECT_TRUE(ReadTextTable(kSession + "xyz_CHARUCO.csv", &xyz_rows, &error)) << error;
  EXPECT_TRUE(ReadTextTable(kSession + "xy_CHARUCO.csv", &xy_rows, &error)) << error;
  std::map<std::string, Eigen::Vector3d> xyz;
  for (size_t i = 1; i < xyz_rows.size(); ++i) {  // sync_index,object_id,keypoint_id,x,y,z,...
    const auto& f = xyz_rows[i].fields;
    xyz[f[0] + "_" + f[2]] = {std::stod(f[3]), std::stod(f[4]), std::stod(f[5])};
  }
  std::vector<std::vector<ControlPointObservation>> points(kCameras);
  for (size_t i = 1; i < xy_rows.size(); ++i) {  // sync_index,cam_id,object_id,keypoint_id,img_loc_x,img_loc_y,...
    const auto& f = xy_rows[i].fields;
    const auto found = xyz.find(f[0] + "_" + f[3]);
    if (found == xyz.end()) continue;
    points[std::stoi(f[1])].push_back({found->first, found->second, {std::stod(f[4]), std::stod(f[5])}});
  }
  return points;
}

// The session's own model's reprojection RMS over the same points, px.
double SessionReprojectionRms(int cam, const std::vector<ControlPointObservation>& points) {
  const std::vector<double> k = TomlNumbers(cam, "matrix"), d = TomlNumbers(cam, "distortions"),
                            r = TomlNumbers(cam, "rotation"), t = TomlNumbers(cam, "translation");
  EXPECT_EQ(k.size(), 9u);
  EXPECT_EQ(d.size(), 5u);
  EXPECT_EQ(r.size(), 9u);
  EXPECT_EQ(t.size(), 3u);
  std::vector<cv::Point3d> world;
  for (const auto& p : points) world.emplace_back(p.point_in_world.x(), p.point_in_world.y(), p.point_in_world.z());
  cv::Mat rvec;
  cv::Rodrigues(cv::Mat(3, 3, CV_64F, const_cast<double*>(r.data())), rvec);
  std::vector<cv::Point2d> image;
  cv::projectPoints(world, rvec, cv::Mat(3, 1, CV_64F, const_cast<double*>(t.data())),
                    cv::Mat(3, 3, CV_64F, const_cast<double*>(k.data())), cv::Mat(d), image);
  double sum_sq = 0.0;
  for (size_t i = 0; i < points.size(); ++i)
    sum_sq += (Eigen::Vector2d(image[i].x, image[i].y) - points[i].uv_px).squaredNorm();
  return std::sqrt(sum_sq / points.size());
}

TEST(CaliscopeDistortion, SixteenParameterDltReprojectsLikeTheSessionsModel) {
  const auto points = ControlPoints();
  for (int c = 0; c < kCameras; ++c) {
    ASSERT_GT(points[c].size(), 100u);
    const double session = SessionReprojectionRms(c, points[c]);
    double rms[3];
    for (int m = 0; m < 3; ++m) {
      CalibrateOptions options;
      options.parameters = std::array{11, 12, 16}[m];
      const DltCalibration cal = CalibrateDlt(points[c], options);
      ASSERT_TRUE(cal.ok()) << cal.message;
      rms[m] = cal.rms_reprojection_px;
    }
    std::printf("cam_%d: %zu points; reprojection RMS: session model %.3f px, DLT 11 %.3f, 12 %.3f, 16 %.3f px\n", c,
                points[c].size(), session, rms[0], rms[1], rms[2]);
    EXPECT_LT(rms[2], 1.1 * session) << "about as well as the session's own model";
    // Better than the 11-parameter DLT, but not by much here: the board
    // stays in a central patch of each image, where the 11 parameters'
    // projective freedom absorbs most of a distortion of 1.4 to 5.2 px RMS,
    // and what is left is dominated by the error of the triangulated
    // corners (the session's own model reprojects at 1.2 to 2.1 px).
    EXPECT_LT(rms[2], 0.99 * rms[0]) << "better than the 11-parameter DLT";
  }
}

// The session's board tracks with u, v taken from the raw columns or not.
std::vector<CameraData> Tracks(bool raw) {
  std::vector<CameraData> cameras;
  for (int c = 1; c <= kCameras; ++c) {
    std::vector<TextRow> table;
    std::string error;
    EXPECT_TRUE(ReadTextTable(kSession + "cam" + std::to_string(c) + "_uv.csv", &table, &error)) << error;
    std::vector<DigitisedRow> rows;
    for (size_t i = 1; i < table.size(); ++i) {  // frame,time_s,marker,u,v,u_raw,v_raw
      const auto& f = table[i].fields;
      rows.push_back({std::stoi(f[0]), std::stod(f[1]), f[2], std::stod(f[raw ? 5 : 3]), std::stod(f[raw ? 6 : 4])});
    }
    CameraData cam;
    DigitisedIssues issues;
    EXPECT_TRUE(BuildCameraData("cam" + std::to_string(c), rows, &cam, &issues, &error)) << error;
    cameras.push_back(std::move(cam));
  }
  return cameras;
}

TEST(CaliscopeDistortion, SyncOnRawPointsWithTheSixteenParameterDltMatchesUndistortedPoints) {
  const auto points = ControlPoints();
  std::ifstream in(kSession + "truth.json");
  const auto truth = nlohmann::json::parse(in)["offsets_s"].get<std::vector<double>>();
  // Raw points with the 16-parameter DLT, against the points undistorted by
  // the session's model with an 11-parameter DLT calibrated from the
  // same control points undistorted the same way.
  std::vector<Dlt> dlt16, dlt11_raw, dlt11_undistorted;
  for (int c = 0; c < kCameras; ++c) {
    CalibrateOptions options;
    options.parameters = 16;
    const DltCalibration cal = CalibrateDlt(points[c], options);
    ASSERT_TRUE(cal.ok()) << cal.message;
    dlt16.push_back(cal.dlt);
    dlt11_raw.push_back(CalibrateDlt(points[c]).dlt);
    const std::vector<double> k = TomlNumbers(c, "matrix"), d = TomlNumbers(c, "distortions");
    std::vector<cv::Point2d> raw, undistorted;
    for (const auto& p : points[c]) raw.emplace_back(p.uv_px.x(), p.uv_px.y());
    const cv::Mat camera_matrix(3, 3, CV_64F, const_cast<double*>(k.data()));
    cv::undistortPoints(raw, undistorted, camera_matrix, cv::Mat(d), cv::noArray(), camera_matrix);
    std::vector<ControlPointObservation> ideal = points[c];
    for (size_t i = 0; i < ideal.size(); ++i) ideal[i].uv_px = {undistorted[i].x, undistorted[i].y};
    const DltCalibration cal11 = CalibrateDlt(ideal);
    ASSERT_TRUE(cal11.ok()) << cal11.message;
    dlt11_undistorted.push_back(cal11.dlt);
  }
  const SyncResult raw = FindOffsets(CamerasInMemory(Tracks(true)), dlt16, {});
  const SyncResult undistorted = FindOffsets(CamerasInMemory(Tracks(false)), dlt11_undistorted, {});
  const SyncResult raw11 = FindOffsets(CamerasInMemory(Tracks(true)), dlt11_raw, {});
  ASSERT_TRUE(raw.ok) << raw.message;
  ASSERT_TRUE(undistorted.ok) << undistorted.message;
  double raw_sum = 0.0, undistorted_sum = 0.0;
  for (int c = 1; c < kCameras; ++c) {
    const double e_raw = raw.cameras[c].offset_s - truth[c], e_und = undistorted.cameras[c].offset_s - truth[c];
    std::printf(
        "cam%d: offset error: raw points, DLT 16 %+.1f ms; undistorted points, DLT 11 %+.1f ms; raw points, DLT 11 "
        "%+.1f ms\n",
        c + 1, e_raw * 1e3, e_und * 1e3, raw11.ok ? (raw11.cameras[c].offset_s - truth[c]) * 1e3 : NAN);
    EXPECT_LT(std::abs(e_raw), 0.030);
    raw_sum += std::abs(e_raw);
    undistorted_sum += std::abs(e_und);
  }
  std::printf("mean |error|: raw + DLT 16 %.1f ms, undistorted + DLT 11 %.1f ms\n", raw_sum / 3e-3,
              undistorted_sum / 3e-3);
  EXPECT_LT(raw_sum, undistorted_sum + 3 * 0.005) << "as close as the undistorted points, within 5 ms a camera";
}

}  // namespace
}  // namespace dltsync
