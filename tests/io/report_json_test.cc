// The sync report (interface.md, "Sync report"): every key the interface
// names, the reference first in its cameras, numbers that JSON cannot hold
// (an infinite interval) written as null, and the mappings read back.
#include "dltsync/io/report_json.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "dltsync/io/html_report.h"
#include "dltsync/io/points_csv.h"

namespace dltsync {
namespace {

SyncResult ThreeCameras() {
  SyncResult r;
  r.ok = true;
  r.reference = 1;
  r.cameras.resize(3);
  const char* names[] = {"cam1", "cam2", "cam3"};
  for (int c = 0; c < 3; ++c) {
    r.cameras[c].name = names[c];
    r.cameras[c].frame_period_s = 0.02;
  }
  r.cameras[1].is_reference = true;
  r.cameras[0].offset_s = -0.0123;
  r.cameras[0].rate = 1.00001;
  r.cameras[0].ci95_s[0] = -0.0124;
  r.cameras[0].ci95_s[1] = -0.0122;
  r.cameras[0].candidates = {{-0.0123, 0.004, 1.00001}, {1.5877, 0.0045, 1.00002}};
  r.cameras[0].curve = {{-0.02, 0.03}, {0.0, 0.02}};
  r.cameras[2].offset_s = 0.5;
  r.cameras[2].ci95_s[0] = -std::numeric_limits<double>::infinity();
  r.cameras[2].ci95_s[1] = std::numeric_limits<double>::infinity();
  r.genlock = GenlockVerdict::kUndetermined;
  r.reason = "cam1: 2 offsets fit nearly as well";
  r.frames_used = 412;
  r.markers_used = 15;
  return r;
}

TEST(ReportJson, HoldsTheKeysOfTheInterface) {
  const nlohmann::json j = ReportJson(ThreeCameras(), {"dltsync sync ...", {"dlt.csv"}, {{"--tolerance", "0.0005"}}});
  for (const char* key : {"reference", "offset_s", "ci95_s", "offset_frames", "rate", "sigma", "k", "genlock", "reason",
                          "tolerance_s", "frames_used", "markers_used", "candidates", "cameras", "curve", "provenance"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["reference"], "cam2");
  // The two-camera keys describe the first camera that is not the reference.
  EXPECT_DOUBLE_EQ(j["offset_s"].get<double>(), -0.0123);
  EXPECT_DOUBLE_EQ(j["offset_frames"].get<double>(), -0.615);
  EXPECT_DOUBLE_EQ(j["rate"].get<double>(), 1.00001);
  EXPECT_EQ(j["candidates"].size(), 2u);
  EXPECT_DOUBLE_EQ(j["candidates"][1]["rate"].get<double>(), 1.00002);
  EXPECT_DOUBLE_EQ(j["cameras"][0]["candidates"][1]["offset_s"].get<double>(), 1.5877);
  EXPECT_EQ(j["curve"].size(), 2u);
  EXPECT_EQ(j["genlock"], "undetermined");
  EXPECT_EQ(j["cameras"].size(), 3u);
  EXPECT_TRUE(j["cameras"][2]["ci95_s"][0].is_null()) << "an infinite bound is not a number JSON can hold";
  EXPECT_EQ(j["provenance"]["inputs"][0], "dlt.csv");
  EXPECT_EQ(j["provenance"]["options"]["--tolerance"], "0.0005");
  EXPECT_EQ(FormatReportJson(ThreeCameras(), {}), ReportJson(ThreeCameras(), {}).dump(1) + "\n");
}

TEST(ReportJson, ItsMappingsReadBack) {
  const std::string path = ::testing::TempDir() + "/dltsync_report_test.json";
  std::ofstream(path) << FormatReportJson(ThreeCameras(), {});
  std::vector<ClockMapping> mappings;
  int reference = -1;
  std::string error;
  ASSERT_TRUE(ReadReportMappings(path, &mappings, &reference, &error)) << error;
  std::remove(path.c_str());
  ASSERT_EQ(mappings.size(), 3u);
  EXPECT_EQ(reference, 1);
  EXPECT_DOUBLE_EQ(mappings[0].offset_s, -0.0123);
  EXPECT_DOUBLE_EQ(mappings[0].rate, 1.00001);
  EXPECT_DOUBLE_EQ(mappings[0].ToReference(1.0), 1.00001 - 0.0123);
  EXPECT_DOUBLE_EQ(mappings[0].ToCamera(mappings[0].ToReference(2.5)), 2.5);
  EXPECT_DOUBLE_EQ(mappings[1].offset_s, 0.0);
}

// report.html from the same model: the page embeds report.json's object and
// the rest, and a name that holds "</" cannot end its <script> early.
TEST(HtmlReport, EmbedsTheModelSafely) {
  RunReport report;
  report.sync = ThreeCameras();
  report.units = "m";
  report.markers.push_back({"tag3</script>", "head", 120, 0.0021});
  report.trajectories["tag3</script>"] = {{0.0, 1.0, 2.0, 3.0, 0.001}};
  report.calibration.push_back({"cam1", 11, 12, {{11, 0.2, 0.3}}, {{"tag0", 0.15}}});
  const std::string page = FormatHtmlReport(report);
  EXPECT_EQ(page.find("tag3</script>"), std::string::npos);
  const size_t begin = page.find("<script id=\"data\" type=\"application/json\">");
  ASSERT_NE(begin, std::string::npos);
  const size_t from = page.find('>', begin) + 1, to = page.find("</script>", from);
  std::string json = page.substr(from, to - from);
  for (size_t at; (at = json.find("<\\/")) != std::string::npos;) json.replace(at, 3, "</");
  const nlohmann::json data = nlohmann::json::parse(json);
  EXPECT_EQ(data["report"], ReportJson(report.sync, report.provenance));
  EXPECT_EQ(data["markers"][0]["marker"], "tag3</script>");
  EXPECT_EQ(data["markers"][0]["label"], "head");
  EXPECT_EQ(data["calibration"][0]["recommended"], 12);
  EXPECT_EQ(data["trajectories"]["tag3</script>"][0][3], 3.0);
}

// The marker set's segments name labels or markers; either way they are
// kept as marker pairs, for the report's stick figure.
TEST(MarkerSet, SegmentsNameLabelsOrMarkers) {
  const std::string path = ::testing::TempDir() + "/markers_segments.json";
  std::ofstream(path) << R"({"tag100": "l_wrist", "tag102": "l_elbow", "tag104": "l_shoulder",
                             "segments": [["l_wrist", "l_elbow"], ["tag102", "l_shoulder"]]})";
  MarkerSet set;
  std::string error;
  ASSERT_TRUE(ReadMarkerSet(path, &set, &error)) << error;
  EXPECT_EQ(set.labels.size(), 3u);
  EXPECT_EQ(set.labels.count("segments"), 0u);
  const std::vector<std::pair<std::string, std::string>> expected = {{"tag100", "tag102"}, {"tag102", "tag104"}};
  EXPECT_EQ(set.segments, expected);
}

// A 9-minute scan over every allowed offset (one point a frame, 54,000) is
// stored in at most a few thousand points: every minimum's neighbourhood
// whole, the lowest and highest point elsewhere, in order.
TEST(ReportJson, LongScanCurvesAreDecimatedKeepingTheMinima) {
  CameraSync cam;
  cam.frame_period_s = 0.02;
  for (int i = 0; i < 54000; ++i) {
    const double t = -540.0 + 0.02 * i;
    cam.curve.emplace_back(t, 0.01 + 0.001 * std::sin(t) + 0.0001 * std::abs(t - 123.46));
  }
  cam.candidates = {{123.46, 0.01}, {-200.0, 0.011}};
  const auto stored = StoredCurve(cam);
  EXPECT_LT(stored.size(), kMaxStoredCurvePoints + 2 * 81);
  EXPECT_TRUE(std::is_sorted(stored.begin(), stored.end()));
  // Around each candidate every point is kept: the 79 within 40 frames.
  for (double candidate : {123.46, -200.0})
    EXPECT_GE(std::count_if(stored.begin(), stored.end(),
                            [&](const auto& p) { return std::abs(p.first - candidate) < 0.79; }),
              79);
  // The whole curve's lowest point survives, and no point is invented.
  const auto lowest = *std::min_element(cam.curve.begin(), cam.curve.end(),
                                        [](const auto& a, const auto& b) { return a.second < b.second; });
  EXPECT_NE(std::find(stored.begin(), stored.end(), lowest), stored.end());
  for (const auto& p : stored) EXPECT_NE(std::find(cam.curve.begin(), cam.curve.end(), p), cam.curve.end());
  // A short curve is stored whole.
  cam.curve.resize(500);
  EXPECT_EQ(StoredCurve(cam), cam.curve);
}

}  // namespace
}  // namespace dltsync
