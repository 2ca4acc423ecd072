// The whole tool on the committed sample videos (sample_videos/): dltsync run
// recovers the true offset to well under 1/20 of a frame and the landmarks to
// millimetres; check-genlock says genlocked for the genlocked pair (exit 0)
// and not genlocked for the other (exit 3); bad input exits 1 leaving nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "e2e/shell.h"
#include "rendered_truth.h"

namespace dltsync {
namespace {

namespace fs = std::filesystem;
const fs::path kSamples = fs::path(DLTSYNC_TEST_DATA_DIR) / ".." / ".." / "sample_videos";

using testing::ConsoleMessages;
using testing::HeadlessChromium;
using testing::ReadText;
using testing::Shell;
using testing::ViewPixels;

int Dltsync(const std::string& args, const fs::path& log) {
  return testing::Shell(std::string(DLTSYNC_BINARY) + " " + args, log);
}

nlohmann::json Json(const fs::path& p) { return testing::ReadJson(p); }

std::string Videos(const std::string& name) {
  const fs::path d = kSamples / name;
  return (d / "cam1.mp4").string() + " " + (d / "cam2.mp4").string() + " --object " + (d / "object.json").string();
}

using testing::LandmarkRms;

class VideoPipeline : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("dltsync_video_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(VideoPipeline, RunRecoversTheOffsetAndTheLandmarks) {
  const fs::path out = dir_ / "run";
  ASSERT_EQ(Dltsync("run " + Videos("giant_circles") + " --out " + out.string() + " --status-json " +
                        (dir_ / "status.json").string(),
                    dir_ / "log.txt"),
            0);
  // How it ended, for workflows: the calibration's figures report.json lacks.
  const auto status = Json(dir_ / "status.json");
  EXPECT_EQ(status["exit_status"], 0);
  EXPECT_EQ(status["message"], "");
  EXPECT_EQ(status["calibration"]["cameras"].size(), 2u);
  EXPECT_GT(status["calibration"]["dlt_error"].get<double>(), 0.0);
  EXPECT_LT(status["calibration"]["dlt_error"].get<double>(), 0.005);  // m; 0.8 mm measured
  EXPECT_EQ(status["calibration"]["units"], "m");
  for (const char* f : {"cam1_uv.csv", "cam2_uv.csv", "dlt.csv", "report.json", "points3d.csv", "points3d.trc",
                        "points3d.c3d", "report.html"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto truth = Json(kSamples / "giant_circles" / "truth.json");
  const auto report = Json(out / "report.json");
  const double true_offset = truth["cameras"][1]["offset_s"].get<double>();
  const double frame_s = 1.0 / truth["cameras"][1]["fps"].get<double>();
  EXPECT_NEAR(report["offset_s"].get<double>(), true_offset, frame_s / 20);
  EXPECT_LE(report["ci95_s"][0].get<double>(), true_offset);
  EXPECT_GE(report["ci95_s"][1].get<double>(), true_offset);
  // The interval includes the calibration's share (control points given).
  EXPECT_EQ(report["interval_includes"], nlohmann::json({"digitising noise", "calibration"}));
  EXPECT_GT(report["cameras"][1]["calibration_sigma_s"].get<double>(), 0.0);
  EXPECT_EQ(report["calibration_share_from"], "control points");
  EXPECT_FALSE(report["calibration_refinement"]["tried"].get<bool>());
  EXPECT_EQ(report["genlock"], "not-genlocked");
  // The TRC holds the moving markers; the CSV every marker, the object's too.
  std::ifstream trc_in(out / "points3d.trc");
  std::string trc_line;
  for (int k = 0; k < 4; ++k) std::getline(trc_in, trc_line);  // the fourth line: the labels
  const std::string csv = ReadText(out / "points3d.csv");
  int object_points_in_csv = 0;
  const auto object = Json(kSamples / "giant_circles" / "object.json");
  for (const auto& point : object["points"]) {
    const std::string name = point["name"].get<std::string>();
    EXPECT_EQ(("\t" + trc_line + "\t").find("\t" + name + "\t"), std::string::npos) << name;
    object_points_in_csv += csv.find("," + name + ",") != std::string::npos;
  }
  EXPECT_GT(object_points_in_csv, 15);
  EXPECT_NE(trc_line.find("\ttag101\t"), std::string::npos) << trc_line;
  // Landmarks against the truth at the reference frames: millimetres.
  int n = 0;
  const double rms = LandmarkRms(truth, out / "points3d.csv", &n);
  ASSERT_GT(n, 500);
  EXPECT_LT(rms, 0.004);  // measured 1.1 mm
  // report.html in a real headless browser (Debian's chromium): its script
  // ran to the end without a console message, drew the 3D view, and shows
  // report.json's numbers; a screenshot at a laptop's width and a phone's.
  ASSERT_TRUE(fs::exists("/usr/bin/chromium")) << "install chromium (scripts/install-deps.sh)";
  const std::string chromium = HeadlessChromium(dir_ / "chromium-profile");
  const fs::path report_html = out / "report.html";
  ASSERT_EQ(Shell(chromium + " --dump-dom file://" + report_html.string(), dir_ / "dom.html", dir_ / "chromium.log"),
            0);
  const std::string page = ReadText(dir_ / "dom.html");
  EXPECT_NE(page.find("data-status=\"ok\""), std::string::npos) << page.substr(0, 2000);
  EXPECT_TRUE(ConsoleMessages(ReadText(dir_ / "chromium.log")).empty())
      << ::testing::PrintToString(ConsoleMessages(ReadText(dir_ / "chromium.log")));
  EXPECT_GT(ViewPixels(page), 500) << "the 3D view drew (nearly) nothing";
  char offset_ms[32];
  std::snprintf(offset_ms, sizeof offset_ms, "id=\"offset-ms\">%.3f<", report["offset_s"].get<double>() * 1e3);
  EXPECT_NE(page.find(offset_ms), std::string::npos) << offset_ms;
  EXPECT_NE(page.find(report["genlock"].get<std::string>() + ": "), std::string::npos);
  for (const char* size : {"1280,2900", "390,5200"}) {
    const fs::path png = dir_ / ("report-" + std::string(size).substr(0, std::string(size).find(',')) + ".png");
    EXPECT_EQ(Shell(chromium + " --hide-scrollbars --window-size=" + size + " --screenshot=" + png.string() +
                        " file://" + report_html.string(),
                    dir_ / "screenshot.log"),
              0);
    EXPECT_GT(fs::file_size(png), 50000u);
    std::printf("report.html screenshot: %s\n", png.string().c_str());
  }
  // A second run into the same directory needs --force.
  EXPECT_EQ(Dltsync("run " + Videos("giant_circles") + " --out " + out.string(), dir_ / "log2.txt"), 1);
}

// A long recording's path on the 3 s sample: with --sync-span 1.5 the sync
// looks at 6 windows of 0.25 s of the reference, reads cam2 in parts, and
// the 3D points are reconstructed in 2 windows through the spools. It still
// finds the offset, gives the same points as the whole recording to within
// their noise, and its offset is the one `sync` gives from the CSVs it
// wrote (and calibrate and reconstruct give its DLTs and points).
TEST_F(VideoPipeline, RunInWindowsAsALongRecordingIs) {
  const fs::path whole = dir_ / "whole", windows = dir_ / "windows";
  ASSERT_EQ(Dltsync("run " + Videos("giant_circles") + " --out " + whole.string(), dir_ / "whole.txt"), 0);
  ASSERT_EQ(
      Dltsync("run " + Videos("giant_circles") + " --sync-span 1.5 --out " + windows.string(), dir_ / "windows.txt"), 0)
      << ReadText(dir_ / "windows.txt");
  const auto truth = Json(kSamples / "giant_circles" / "truth.json");
  const double true_offset = truth["cameras"][1]["offset_s"].get<double>();
  const double frame_s = 1.0 / truth["cameras"][1]["fps"].get<double>();
  const auto report = Json(windows / "report.json");
  EXPECT_NEAR(report["offset_s"].get<double>(), true_offset, frame_s / 20);
  EXPECT_LE(report["ci95_s"][0].get<double>(), true_offset);
  EXPECT_GE(report["ci95_s"][1].get<double>(), true_offset);
  EXPECT_LT(report["frames_used"].get<int>(), 80);  // 6 windows of 12-13 frames
  int n_whole = 0, n_windows = 0;
  const double rms_whole = LandmarkRms(truth, whole / "points3d.csv", &n_whole);
  const double rms_windows = LandmarkRms(truth, windows / "points3d.csv", &n_windows);
  EXPECT_EQ(n_windows, n_whole);
  EXPECT_LT(rms_windows, 1.2 * rms_whole);
  std::printf("offset %+.3f ms in windows (truth %+.3f); landmarks %.2f mm whole, %.2f mm in windows\n",
              report["offset_s"].get<double>() * 1e3, true_offset * 1e3, rms_whole * 1e3, rms_windows * 1e3);
  // The same numbers from run's own files.
  const std::string uv = " --uv " + (windows / "cam1_uv.csv").string() + " --uv " + (windows / "cam2_uv.csv").string() +
                         " --dlt " + (windows / "dlt.csv").string();
  // (--object: the control points for the calibration's share of the interval.)
  const std::string object = " --object " + (kSamples / "giant_circles" / "object.json").string();
  ASSERT_EQ(
      Dltsync("sync" + uv + object + " --sync-span 1.5 --out " + (dir_ / "sync.json").string(), dir_ / "sync.txt"), 0)
      << ReadText(dir_ / "sync.txt");
  // One data path: sync, calibrate and reconstruct on run's own files give
  // run's results to the last byte (the provenance aside).
  auto again = Json(dir_ / "sync.json"), ran = report;
  again.erase("provenance");
  ran.erase("provenance");
  EXPECT_EQ(again, ran);
  ASSERT_EQ(Dltsync("calibrate --object " + (kSamples / "giant_circles" / "object.json").string() + " --uv " +
                        (windows / "cam1_uv.csv").string() + " --uv " + (windows / "cam2_uv.csv").string() + " --out " +
                        (dir_ / "dlt.csv").string(),
                    dir_ / "calibrate.txt"),
            0);
  EXPECT_TRUE(ReadText(dir_ / "dlt.csv") == ReadText(windows / "dlt.csv"));
  // (reconstruct's windows are of 60 s: the whole run's points.)
  const std::string whole_uv = " --uv " + (whole / "cam1_uv.csv").string() + " --uv " +
                               (whole / "cam2_uv.csv").string() + " --dlt " + (whole / "dlt.csv").string();
  ASSERT_EQ(Dltsync("reconstruct" + whole_uv + " --report " + (whole / "report.json").string() + " --out " +
                        (dir_ / "points3d.csv").string(),
                    dir_ / "reconstruct.txt"),
            0)
      << ReadText(dir_ / "reconstruct.txt");
  EXPECT_TRUE(ReadText(dir_ / "points3d.csv") == ReadText(whole / "points3d.csv"));
}

// --refine-calibration on: the refinement is tried and either kept (dlt.csv
// the refined DLTs, dlt_before_refinement.csv the calibration's) or not,
// with the reason; either way the offset stays within its interval of the
// truth and report.json says the DLT errors before and after, and where the
// interval's calibration share came from.
TEST_F(VideoPipeline, RefinedCalibrationIsReportedAndKeptOnlyWhenChecked) {
  const fs::path out = dir_ / "refined";
  ASSERT_EQ(
      Dltsync("run " + Videos("giant_circles") + " --refine-calibration on --out " + out.string(), dir_ / "log.txt"), 0)
      << ReadText(dir_ / "log.txt");
  const auto truth = Json(kSamples / "giant_circles" / "truth.json");
  const auto report = Json(out / "report.json");
  const auto& refinement = report["calibration_refinement"];
  ASSERT_TRUE(refinement["tried"].get<bool>());
  const bool used = refinement["used"].get<bool>();
  EXPECT_EQ(used, refinement["reason"].get<std::string>().empty()) << refinement.dump();
  EXPECT_EQ(used, fs::exists(out / "dlt_before_refinement.csv"));
  EXPECT_GT(refinement["dlt_error_before"].get<double>(), 0.0);
  EXPECT_GT(refinement["held_out_dlt_error_before"].get<double>(), 0.0);
  // The calibration's share of the interval: the refinement's covariance
  // where it was kept, the control points' otherwise.
  EXPECT_EQ(report["calibration_share_from"], used ? "refinement covariance" : "control points");
  if (used) EXPECT_GT(refinement["detection_sigma_px"].get<double>(), 0.0);
  const double true_offset = truth["cameras"][1]["offset_s"].get<double>();
  EXPECT_LE(report["ci95_s"][0].get<double>(), true_offset);
  EXPECT_GE(report["ci95_s"][1].get<double>(), true_offset);
  std::printf("refinement %s (%s): offset %+.3f ms (truth %+.3f), held-out DLT error %.4f -> %.4f m\n",
              used ? "kept" : "not kept", refinement["reason"].get<std::string>().c_str(),
              report["offset_s"].get<double>() * 1e3, true_offset * 1e3,
              refinement["held_out_dlt_error_before"].get<double>(),
              refinement["held_out_dlt_error_after"].get<double>());
}

TEST_F(VideoPipeline, CheckGenlockTellsTheGenlockedPairFromTheOther) {
  EXPECT_EQ(Dltsync("check-genlock " + Videos("genlocked"), dir_ / "a.txt"), 0);
  EXPECT_EQ(Dltsync("check-genlock " + Videos("giant_circles"), dir_ / "b.txt"), 3);
  std::ifstream in(dir_ / "a.txt");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("genlocked"), std::string::npos) << ss.str();
}

TEST_F(VideoPipeline, BadInputExitsOneAndLeavesNothing) {
  const fs::path out = dir_ / "run";
  // A file that is not a video.
  std::ofstream(dir_ / "not_video.mp4") << "this is text, not a video";
  EXPECT_EQ(Dltsync("run " + (dir_ / "not_video.mp4").string() + " " + Videos("genlocked") + " --out " + out.string(),
                    dir_ / "log.txt"),
            1);
  EXPECT_FALSE(fs::exists(out));
  // An object whose point names the videos do not show.
  std::ofstream(dir_ / "object.json") << R"({"points": [{"name": "pole1", "xyz": [0, 0, 0]}]})";
  const fs::path d = kSamples / "genlocked";
  EXPECT_EQ(Dltsync("run " + (d / "cam1.mp4").string() + " " + (d / "cam2.mp4").string() + " --object " +
                        (dir_ / "object.json").string() + " --out " + out.string(),
                    dir_ / "log2.txt"),
            1);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(ReadText(dir_ / "log2.txt").find("none of the object"), std::string::npos) << ReadText(dir_ / "log2.txt");
  // Calibration videos that do not exist: they (not the trial videos) are
  // what --calib-video digitises, and the error names them.
  EXPECT_EQ(Dltsync("run " + Videos("genlocked") + " --out " + out.string() + " --calib-video " +
                        (dir_ / "calib1.mp4").string() + " --calib-video " + (dir_ / "calib2.mp4").string(),
                    dir_ / "log_calib.txt"),
            1);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(ReadText(dir_ / "log_calib.txt").find("calib1.mp4"), std::string::npos) << ReadText(dir_ / "log_calib.txt");
  // One video without markers (a camera looking away from everything).
  {
    nlohmann::json scene = {
        {"duration_s", 0.2},
        {"background", "cluttered"},
        {"cameras",
         {{{"size", {320, 240}}, {"focal_px", 300}, {"position", {0, -8, 1.5}}, {"look_at", {0, -20, 1.5}}}}}};
    std::ofstream(dir_ / "away.json") << scene.dump();
  }
  ASSERT_EQ(
      Dltsync("render " + (dir_ / "away.json").string() + " --out " + (dir_ / "away").string(), dir_ / "away.txt"), 0);
  EXPECT_EQ(
      Dltsync("run " + (dir_ / "away" / "cam1.mp4").string() + " " + Videos("genlocked") + " --out " + out.string(),
              dir_ / "log4.txt"),
      1);
  EXPECT_FALSE(fs::exists(out));
  {
    std::ifstream away_log(dir_ / "log4.txt");
    std::stringstream text;
    text << away_log.rdbuf();
    EXPECT_NE(text.str().find("no tag36h11 marker found"), std::string::npos) << text.str();
  }
  // An object with fewer than 6 of its points in view: the DLT is refused.
  {
    const auto object = Json(d / "object.json");
    nlohmann::json five = object;
    five["points"] = nlohmann::json::array();
    for (int i = 0; i < 5; ++i) five["points"].push_back(object["points"][i]);
    std::ofstream(dir_ / "five.json") << five.dump();
  }
  EXPECT_EQ(Dltsync("run " + (d / "cam1.mp4").string() + " " + (d / "cam2.mp4").string() + " --object " +
                        (dir_ / "five.json").string() + " --out " + out.string(),
                    dir_ / "log5.txt"),
            1);
  EXPECT_FALSE(fs::exists(out));
  {
    std::ifstream five_log(dir_ / "log5.txt");
    std::stringstream text;
    text << five_log.rdbuf();
    EXPECT_NE(text.str().find("at least 6"), std::string::npos) << text.str();
  }
  // A truncated video: what decoded is reported, nothing is written.
  const auto size = fs::file_size(d / "cam1.mp4");
  {
    std::ifstream src(d / "cam1.mp4", std::ios::binary);
    std::string bytes(size / 2, '\0');
    src.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    std::ofstream(dir_ / "truncated.mp4", std::ios::binary) << bytes;
  }
  EXPECT_EQ(Dltsync("detect " + (dir_ / "truncated.mp4").string() + " --out " + (dir_ / "uv.csv").string(),
                    dir_ / "log3.txt"),
            1);
  EXPECT_FALSE(fs::exists(dir_ / "uv.csv"));
}

// Short gaps in the 3D trajectories filled with the splines, marked filled,
// land within millimetres of the truth; calibration from separate videos.
TEST_F(VideoPipeline, FilledGapsAreMarkedAndClose) {
  const fs::path out = dir_ / "run";
  const fs::path calib = kSamples / "genlocked";  // the same cameras, filmed again
  ASSERT_EQ(Dltsync("run " + Videos("giant_circles") + " --out " + out.string() + " --fill-gaps 10 --calib-video " +
                        (calib / "cam1.mp4").string() + " --calib-video " + (calib / "cam2.mp4").string(),
                    dir_ / "log.txt"),
            0);
  const auto truth = Json(kSamples / "giant_circles" / "truth.json");
  std::map<long, nlohmann::json> by_time;
  for (const auto& x : truth["cameras"][0]["samples"])
    by_time[std::lround(x["time_s"].get<double>() * 1e6)] = x["landmarks"];
  std::ifstream points(out / "points3d.csv");
  std::string line;
  std::getline(points, line);
  ASSERT_EQ(line, "time_s,marker,x,y,z,rms_distance,filled");
  int filled = 0;
  double worst = 0.0;
  while (std::getline(points, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    ASSERT_EQ(f.size(), 7u) << line;
    if (f[6] != "1") continue;
    ++filled;
    const auto it = by_time.find(std::lround(std::stod(f[0]) * 1e6));
    if (it == by_time.end() || !it->second.contains(f[1])) continue;
    const auto& p = it->second[f[1]]["xyz"];
    worst = std::max(worst, std::hypot(std::stod(f[2]) - p[0].get<double>(), std::stod(f[3]) - p[1].get<double>(),
                                       std::stod(f[4]) - p[2].get<double>()));
  }
  EXPECT_GT(filled, 0);
  EXPECT_LT(worst, 0.01);  // measured 3 mm
}

TEST_F(VideoPipeline, UnwritableDirectoryExitsOne) {
  std::ofstream(dir_ / "a_file") << "x";
  EXPECT_EQ(Dltsync("run " + Videos("genlocked") + " --out " + (dir_ / "a_file" / "run").string(), dir_ / "log.txt"),
            1);
  std::ifstream in(dir_ / "log.txt");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("cannot create"), std::string::npos) << ss.str();
}

// A tag id seen at two places in one frame (interface.md): run writes both
// rows to the camera's CSV, says which id repeats, and reconstructs nothing
// of that marker in those frames. Here the body's first four plates carry
// the ids of four of the object's (tag20 to tag23).
TEST_F(VideoPipeline, RunLeavesARepeatedMarkerOutOfItsFrames) {
  nlohmann::json scene = Json(kSamples / "giant_circles.json");
  scene["duration_s"] = 1.0;
  scene["body_first_id"] = 20;
  std::ofstream(dir_ / "twice.json") << scene.dump();
  const fs::path video = dir_ / "twice";
  ASSERT_EQ(Dltsync("render " + (dir_ / "twice.json").string() + " --out " + video.string(), dir_ / "r.txt"), 0);
  const std::string videos = (video / "cam1.mp4").string() + " " + (video / "cam2.mp4").string() + " --object " +
                             (video / "object.json").string();
  ASSERT_EQ(Dltsync("run " + videos + " --out " + (dir_ / "run").string(), dir_ / "run.txt"), 0)
      << ReadText(dir_ / "run.txt");
  const std::string log = ReadText(dir_ / "run.txt");
  EXPECT_NE(log.find("cam1.mp4: tag21: several rows in"), std::string::npos) << log;
  // Which frames of the reference have a marker twice, and at what time.
  std::map<std::string, std::map<std::string, int>> rows_at;  // time -> marker -> rows
  std::ifstream uv(dir_ / "run" / "cam1_uv.csv");
  std::string line;
  std::getline(uv, line);
  while (std::getline(uv, line)) {
    std::stringstream ss(line);
    std::string frame, time, marker;
    std::getline(ss, frame, ','), std::getline(ss, time, ','), std::getline(ss, marker, ',');
    ++rows_at[time][marker];
  }
  int repeated = 0, reconstructed_there = 0;
  for (const auto& [time, markers] : rows_at)
    for (const auto& [marker, n] : markers) repeated += n > 1;
  std::ifstream points(dir_ / "run" / "points3d.csv");
  std::getline(points, line);
  while (std::getline(points, line)) {
    std::stringstream ss(line);
    std::string time, marker;
    std::getline(ss, time, ','), std::getline(ss, marker, ',');
    const auto t = rows_at.find(time);
    reconstructed_there += t != rows_at.end() && t->second.count(marker) && t->second.at(marker) > 1;
  }
  EXPECT_GT(repeated, 4) << "every row of a repeated id is written";
  EXPECT_EQ(reconstructed_there, 0);
}

// The scenes not committed as videos: rendered here, then run and
// check-genlock as a user would. Each recovers its true offset to within
// 1/20 of a frame and is called not genlocked.
class RenderedScenes : public VideoPipeline, public ::testing::WithParamInterface<const char*> {};

TEST_P(RenderedScenes, RunRecoversTheTrueOffset) {
  const fs::path rendered = dir_ / "scene";
  ASSERT_EQ(
      Dltsync("render " + (kSamples / (std::string(GetParam()) + ".json")).string() + " --out " + rendered.string(),
              dir_ / "render.txt"),
      0);
  const auto truth = Json(rendered / "truth.json");
  const std::string videos = (rendered / "cam1.mp4").string() + " " + (rendered / "cam2.mp4").string() + " --object " +
                             (rendered / "object.json").string();
  ASSERT_EQ(Dltsync("run " + videos + " --out " + (dir_ / "run").string(), dir_ / "run.txt"), 0);
  const auto report = Json(dir_ / "run" / "report.json");
  const double frame_s = 1.0 / truth["cameras"][1]["fps"].get<double>();
  EXPECT_NEAR(report["offset_s"].get<double>(), truth["cameras"][1]["offset_s"].get<double>(), frame_s / 20);
  EXPECT_EQ(Dltsync("check-genlock " + videos, dir_ / "genlock.txt"), 3);
}

INSTANTIATE_TEST_SUITE_P(Scenes, RenderedScenes, ::testing::Values("vault", "tumble", "rings", "mixed_rates"));

// A wide-angle lens with strong barrel distortion (action_cam.json: k1 -0.22,
// k2 0.05 at 800 px focal length, about 17 px at the image edges): run
// --model auto picks the 16-parameter DLT, refined with the timing by
// default (--refine-calibration auto), which finds the offset and the
// landmarks as well as the same scene without distortion does with 11
// parameters, unrefined; the 11-parameter DLT leaves a systematic error of
// centimetres.
TEST_F(VideoPipeline, DistortingLensNeedsTheSixteenParameterDlt) {
  nlohmann::json scene = Json(kSamples / "action_cam.json");
  nlohmann::json undistorted = scene;
  for (auto& camera : undistorted["cameras"]) camera["k1"] = 0.0, camera["k2"] = 0.0;
  std::ofstream(dir_ / "undistorted.json") << undistorted.dump();
  struct Case {
    const char* name;
    fs::path scene;
    const char* model;
    double offset_error_s = 0.0, landmark_rms = 0.0;
    long dlt_lines = 0;
    bool refined = false;
  };
  std::vector<Case> cases = {{"distorted, --model 11", kSamples / "action_cam.json", "11"},
                             {"distorted, --model auto", kSamples / "action_cam.json", "auto"},
                             {"undistorted, --model auto", dir_ / "undistorted.json", "auto"}};
  for (size_t i = 0; i < cases.size(); ++i) {
    Case& c = cases[i];
    const fs::path rendered = dir_ / c.scene.stem();
    if (!fs::exists(rendered)) {
      ASSERT_EQ(Dltsync("render " + c.scene.string() + " --out " + rendered.string(), dir_ / "render.txt"), 0);
    }
    const auto truth = Json(rendered / "truth.json");
    const fs::path out = dir_ / ("run" + std::to_string(i));
    ASSERT_EQ(
        Dltsync("run " + (rendered / "cam1.mp4").string() + " " + (rendered / "cam2.mp4").string() + " --object " +
                    (rendered / "object.json").string() + " --out " + out.string() + " --model " + c.model,
                dir_ / "run.txt"),
        0);
    int n = 0;
    c.landmark_rms = LandmarkRms(truth, out / "points3d.csv", &n);
    // Landmarks over 150 frames: about 330 once the plates seen behind
    // another are left out (detect/plate_overlap.h), 500 before.
    EXPECT_GT(n, 250) << c.name;
    std::ifstream dlt(out / "dlt.csv");
    c.dlt_lines = std::count(std::istreambuf_iterator<char>(dlt), std::istreambuf_iterator<char>(), '\n');
    const auto report = Json(out / "report.json");
    c.offset_error_s = report["offset_s"].get<double>() - truth["cameras"][1]["offset_s"].get<double>();
    c.refined = report["calibration_refinement"]["used"].get<bool>();
    std::printf("%s: %ld-line DLT, offset error %+.4f ms, landmark RMS %.2f mm over %d points\n", c.name, c.dlt_lines,
                c.offset_error_s * 1e3, c.landmark_rms * 1e3, n);
  }
  const Case &with11 = cases[0], &with_auto = cases[1], &reference = cases[2];
  EXPECT_EQ(with_auto.dlt_lines, 16);
  EXPECT_EQ(reference.dlt_lines, 11) << "no distortion: the held-out error prefers 11 parameters";
  EXPECT_TRUE(with_auto.refined) << "auto refines DLTs with distortion terms";
  EXPECT_FALSE(with11.refined || reference.refined) << "and not 11-parameter ones";
  const double frame_s = 0.02;
  EXPECT_LT(std::abs(with_auto.offset_error_s), frame_s / 100);
  EXPECT_LT(std::abs(with_auto.offset_error_s), 2 * std::abs(reference.offset_error_s) + 0.05e-3);
  EXPECT_LT(with_auto.landmark_rms, 1.3 * reference.landmark_rms + 0.0005);
  EXPECT_GT(with11.landmark_rms, 0.05) << "centimetres of systematic error";
}

// Blob markers end to end: spheres rendered on the body (H.264), digitised
// by `detect --blobs bright`, named from the first frame's
// positions: every row carries a name of the set, sits on that landmark's
// true position (sub-pixel), and each marker is followed through most
// frames. Without first-frame positions the names are blob1, blob2, ...; first-frame positions
// naming a marker twice is refused, naming the file.
// First-frame positions of blobs as a user would write them: each blob that `detect
// --blobs` found in the first frame (unnamed_csv), named after the landmark
// it shows in camera `camera` of the truth.
nlohmann::json NameBlobsAsTheTruth(const fs::path& unnamed_csv, const nlohmann::json& truth, int camera) {
  nlohmann::json names = {{"markers", nlohmann::json::array()}};
  std::ifstream unnamed(unnamed_csv);
  std::string line;
  std::getline(unnamed, line);
  while (std::getline(unnamed, line) && line.rfind("0,", 0) == 0) {
    std::stringstream ss(line);
    std::string frame, t, marker, u, v;
    std::getline(ss, frame, ','), std::getline(ss, t, ','), std::getline(ss, marker, ',');
    std::getline(ss, u, ','), std::getline(ss, v, ',');
    EXPECT_EQ(marker.rfind("blob", 0), 0u) << marker;
    for (const auto& [name, mark] : truth["cameras"][camera]["samples"][0]["landmarks"].items())
      if (std::hypot(std::stod(u) - mark["uv"][0].get<double>(), std::stod(v) - mark["uv"][1].get<double>()) < 1.0)
        names["markers"].push_back({{"name", name}, {"uv", {std::stod(u), std::stod(v)}}});
  }
  return names;
}

// Giant circles with sphere markers and no object, filmed at 720p by a
// camera at each of `positions` (m), cam k offset by offsets_s[k].
nlohmann::json SphereScene(double duration_s, const std::vector<std::array<double, 3>>& positions,
                           const std::vector<double>& offsets_s) {
  nlohmann::json cameras = nlohmann::json::array();
  for (size_t k = 0; k < positions.size(); ++k)
    cameras.push_back({{"size", {1280, 720}},
                       {"focal_px", 1400},
                       {"position", positions[k]},
                       {"look_at", {0.3, 0, 2.7}},
                       {"fps", 50},
                       {"offset_s", offsets_s[k]},
                       {"exposure_s", 0.002},
                       {"noise_sigma", 1.5},
                       {"codec", "h264"},
                       {"crf", 18}});
  return {{"seed", 9},
          {"duration_s", duration_s},
          {"movement", "giant_circle"},
          {"body_markers", "spheres"},
          {"sphere_radius_m", 0.035},
          {"object", {{"kind", "points"}, {"points", nlohmann::json::array()}}},
          {"cameras", cameras}};
}

TEST_F(VideoPipeline, BlobMarkersAreDigitisedAndNamed) {
  const nlohmann::json scene = SphereScene(1.0, {{-6, -6, 2.5}}, {0.0});
  std::ofstream(dir_ / "spheres.json") << scene.dump();
  const fs::path video = dir_ / "spheres";
  ASSERT_EQ(Dltsync("render " + (dir_ / "spheres.json").string() + " --out " + video.string(), dir_ / "r.txt"), 0);
  const auto truth = Json(video / "truth.json");
  const std::string mp4 = (video / "cam1.mp4").string();
  // Unnamed first; then named as a user would name them: each blob of the
  // first frame given the name of the landmark it shows.
  ASSERT_EQ(Dltsync("detect " + mp4 + " --blobs bright --out " + (dir_ / "unnamed.csv").string(), dir_ / "d.txt"), 0);
  const nlohmann::json names = NameBlobsAsTheTruth(dir_ / "unnamed.csv", truth, 0);
  ASSERT_GE(names["markers"].size(), 10u);
  std::ofstream(dir_ / "names.json") << names.dump();
  ASSERT_EQ(Dltsync("detect " + mp4 + " --blobs bright --blob-names " + (dir_ / "names.json").string() + " --out " +
                        (dir_ / "uv.csv").string(),
                    dir_ / "d.txt"),
            0);
  std::map<int, const nlohmann::json*> by_index;
  for (const auto& s : truth["cameras"][0]["samples"]) by_index[s["index"].get<int>()] = &s;
  std::ifstream csv(dir_ / "uv.csv");
  std::string line;
  std::getline(csv, line);
  std::map<std::string, int> rows_per_marker;
  double sum_sq = 0.0;
  int rows = 0;
  while (std::getline(csv, line)) {
    std::stringstream ss(line);
    std::string frame, t, marker, u, v;
    std::getline(ss, frame, ','), std::getline(ss, t, ','), std::getline(ss, marker, ',');
    std::getline(ss, u, ','), std::getline(ss, v, ',');
    const auto& landmarks = (*by_index.at(std::stoi(frame)))["landmarks"];
    ASSERT_TRUE(landmarks.contains(marker)) << marker;
    const auto& uv = landmarks[marker]["uv"];
    sum_sq += std::pow(std::stod(u) - uv[0].get<double>(), 2) + std::pow(std::stod(v) - uv[1].get<double>(), 2);
    ++rows, ++rows_per_marker[marker];
  }
  const int frames = static_cast<int>(by_index.size());
  std::printf("%d rows of %zu named markers over %d frames, centre RMS %.4f px\n", rows, rows_per_marker.size(), frames,
              std::sqrt(sum_sq / (2 * rows)));
  EXPECT_EQ(rows_per_marker.size(), names["markers"].size());
  EXPECT_LT(std::sqrt(sum_sq / (2 * rows)), 0.1);  // per coordinate
  EXPECT_GT(rows, static_cast<int>(0.8 * frames * names["markers"].size()));

  // First-frame positions that name a marker twice, and --blob-names without --blobs.
  std::ofstream(dir_ / "twice.json") << R"({"markers": [{"name": "a", "uv": [1, 2]}, {"name": "a", "uv": [3, 4]}]})";
  EXPECT_EQ(Dltsync("detect " + mp4 + " --blobs bright --blob-names " + (dir_ / "twice.json").string() + " --out " +
                        (dir_ / "x.csv").string(),
                    dir_ / "e.txt"),
            1);
  std::ifstream err(dir_ / "e.txt");
  std::string message((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(message.find("twice.json"), std::string::npos) << message;
  EXPECT_NE(message.find("given twice"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(dir_ / "x.csv"));
  EXPECT_EQ(Dltsync("detect " + mp4 + " --blob-names " + (dir_ / "names.json").string() + " --out " +
                        (dir_ / "x.csv").string(),
                    dir_ / "e.txt"),
            2);
}

// run with blob markers: two cameras of sphere markers, each video's blobs
// named by its own first-frame positions, the true DLTs given (--dlt: the object file
// is then only read, its points need not be in view). What it measures is
// the plumbing: names that agree between cameras and the offset found from
// them. Two views either side of the bar keep every identity; from a camera
// at (5, -7, 2.2) instead, cam2's ankles cross and the tracker hands one
// ankle's name to the other's blob for 30 frames, and the offset is 3 ms off
// (the closing note of issue 4).
TEST_F(VideoPipeline, RunWithBlobMarkersFindsTheOffset) {
  const nlohmann::json scene = SphereScene(1.5, {{-6, -6, 2.5}, {6, -6, 2.5}}, {0.0, 0.0137});
  std::ofstream(dir_ / "spheres.json") << scene.dump();
  const fs::path video = dir_ / "spheres";
  ASSERT_EQ(Dltsync("render " + (dir_ / "spheres.json").string() + " --out " + video.string(), dir_ / "r.txt"), 0);
  const auto truth = Json(video / "truth.json");
  std::string names_args, videos;
  for (int c = 0; c < 2; ++c) {
    const std::string mp4 = (video / ("cam" + std::to_string(c + 1) + ".mp4")).string();
    const fs::path unnamed = dir_ / ("unnamed" + std::to_string(c) + ".csv");
    ASSERT_EQ(Dltsync("detect " + mp4 + " --blobs bright --out " + unnamed.string(), dir_ / "d.txt"), 0);
    const nlohmann::json names = NameBlobsAsTheTruth(unnamed, truth, c);
    ASSERT_GE(names["markers"].size(), 10u);
    const fs::path names_path = dir_ / ("names" + std::to_string(c) + ".json");
    std::ofstream(names_path) << names.dump();
    names_args += " --blob-names " + names_path.string();
    videos += " " + mp4;
  }
  {
    std::ofstream dlt(dir_ / "dlt.csv");
    for (int k = 0; k < 11; ++k)
      dlt << std::setprecision(17) << truth["cameras"][0]["L"][k].get<double>() << ","
          << truth["cameras"][1]["L"][k].get<double>() << "\n";
  }
  // Given DLTs, no calibration object is needed.
  const std::string common = "run" + videos + " --dlt " + (dir_ / "dlt.csv").string();
  const fs::path out = dir_ / "run";
  ASSERT_EQ(Dltsync(common + " --blobs bright" + names_args + " --out " + out.string(), dir_ / "run.txt"), 0);
  const auto report = Json(out / "report.json");
  const double offset = report["offset_s"].get<double>();  // cam2 against cam1
  const double true_offset = truth["cameras"][1]["offset_s"].get<double>();
  const auto& ci = report["ci95_s"];
  std::printf("offset %+.3f ms (truth %+.3f ms), 95%% interval [%+.3f, %+.3f] ms\n", offset * 1e3, true_offset * 1e3,
              ci[0].get<double>() * 1e3, ci[1].get<double>() * 1e3);
  EXPECT_NEAR(offset, true_offset, 0.2e-3);
  EXPECT_LE(ci[0].get<double>(), true_offset);
  EXPECT_GE(ci[1].get<double>(), true_offset);
  int n = 0;
  const double rms = LandmarkRms(truth, out / "points3d.csv", &n);
  std::printf("%d landmark points, RMS %.1f mm\n", n, rms * 1e3);
  EXPECT_GT(n, 500);
  EXPECT_LT(rms, 0.005);  // every point under its own landmark's name
  // One file of first-frame positions for two videos is refused, saying what is missing.
  EXPECT_EQ(Dltsync(common + " --blobs bright --blob-names " + (dir_ / "names0.json").string() + " --out " +
                        (dir_ / "x").string(),
                    dir_ / "e.txt"),
            1);
  const std::string message = ReadText(dir_ / "e.txt");
  EXPECT_NE(message.find("one --blob-names file of first-frame positions per video"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(dir_ / "x"));
}

// Failures lose nothing: an interrupted render or run (SIGINT) exits 130
// and leaves no file; a file-size limit (a full disk, as write(2) sees it)
// and an output under a regular file exit 1 and leave nothing; rerunning
// after the fix gives the result of a run that never failed.
TEST_F(VideoPipeline, InterruptedOrFailedWritesLeaveNothing) {
  // Interrupted once it has said it is at work (its first line on stderr:
  // its handler is installed by then), not after a fixed time, which a busy
  // machine makes too short (the signal comes before the handler, and is
  // lost: sh starts background jobs with SIGINT ignored) or too long. The
  // log of the call before is removed first: else the loop could see it
  // before the new job's redirection empties it, and signal too early (seen
  // once under the test command's load: the run then finished with 0).
  const auto interrupted = [&](const std::string& args) {
    const std::string log = (dir_ / "i.txt").string();
    const std::string cmd = "sh -c 'rm -f " + log + "; " + std::string(DLTSYNC_BINARY) + " " + args + " > " + log +
                            " 2>&1 & p=$!; n=0; while [ ! -s " + log +
                            " ] && [ $n -lt 1200 ]; do sleep 0.05; n=$((n+1)); done; kill -INT $p; wait $p'";
    const int raw = std::system(cmd.c_str());
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  };
  const fs::path rendering = dir_ / "rendering";
  EXPECT_EQ(interrupted("render " + (kSamples / "vault.json").string() + " --out " + rendering.string()), 130);
  EXPECT_FALSE(fs::exists(rendering)) << "the half-rendered videos and their directory are gone";
  std::ifstream log(dir_ / "i.txt");
  std::stringstream ss;
  ss << log.rdbuf();
  EXPECT_NE(ss.str().find("interrupted"), std::string::npos) << ss.str();
  const fs::path out = dir_ / "run";
  EXPECT_EQ(interrupted("run " + Videos("giant_circles") + " --out " + out.string()), 130);
  EXPECT_FALSE(fs::exists(out));
  // Files over 64 KiB fail to write, as on a full disk.
  const std::string limited = "sh -c 'ulimit -f 64; " + std::string(DLTSYNC_BINARY) + " run " +
                              Videos("giant_circles") + " --out " + out.string() + "' > " +
                              (dir_ / "full.txt").string() + " 2>&1";
  const int raw = std::system(limited.c_str());
  EXPECT_EQ(WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, 1);
  EXPECT_FALSE(fs::exists(out));
  std::ifstream full_log(dir_ / "full.txt");
  std::stringstream full;
  full << full_log.rdbuf();
  EXPECT_NE(full.str().find("File too large"), std::string::npos) << full.str();
  // An output path under a regular file.
  std::ofstream(dir_ / "a_file") << "x";
  EXPECT_EQ(
      Dltsync("run " + Videos("giant_circles") + " --out " + (dir_ / "a_file" / "run").string(), dir_ / "notdir.txt"),
      1);
  // After the fix, the same result as a run that never failed.
  ASSERT_EQ(Dltsync("run " + Videos("giant_circles") + " --out " + out.string(), dir_ / "ok.txt"), 0);
  ASSERT_EQ(Dltsync("run " + Videos("giant_circles") + " --out " + (dir_ / "again").string(), dir_ / "ok2.txt"), 0);
  EXPECT_EQ(Json(out / "report.json")["offset_s"], Json(dir_ / "again" / "report.json")["offset_s"]);
  for (const char* f : {"points3d.csv", "dlt.csv", "cam1_uv.csv"}) {
    std::ifstream a(out / f), b(dir_ / "again" / f);
    std::stringstream sa, sb;
    sa << a.rdbuf();
    sb << b.rdbuf();
    EXPECT_EQ(sa.str(), sb.str()) << f;
  }
}

// detect --overlay writes a video of what was digitised, frame for frame.
TEST_F(VideoPipeline, OverlayVideoHasEveryFrame) {
  const fs::path overlay = dir_ / "overlay.mp4";
  ASSERT_EQ(Dltsync("detect " + (kSamples / "genlocked" / "cam1.mp4").string() + " --out " +
                        (dir_ / "uv.csv").string() + " --overlay " + overlay.string(),
                    dir_ / "log.txt"),
            0);
  ASSERT_TRUE(fs::exists(overlay));
  EXPECT_FALSE(fs::exists(overlay.string() + ".partial.mp4"));
  // Its frames decode: detect it in turn (the circles do not hide the tags).
  ASSERT_EQ(Dltsync("detect " + overlay.string() + " --out " + (dir_ / "uv2.csv").string(), dir_ / "log2.txt"), 0);
  std::ifstream in(dir_ / "log2.txt");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find(": 150 frames"), std::string::npos) << ss.str();
}

// A printed sheet closes the loop: the SVG rasterised by Chromium, decoded
// by FFmpeg, read back by libapriltag with the ids it was made for.
TEST_F(VideoPipeline, TagSheetsDecodeToTheirIds) {
  const fs::path sheet = dir_ / "sheet.svg";
  ASSERT_EQ(Dltsync("tags --ids 100:105 --size-mm 50 --out " + sheet.string(), dir_ / "tags.txt"), 0);
  ASSERT_TRUE(fs::exists(sheet));
  const fs::path png = dir_ / "sheet.png";
  ASSERT_EQ(Shell(HeadlessChromium(dir_ / "profile") + " --window-size=800,1130 --screenshot=" + png.string() +
                      " file://" + sheet.string(),
                  dir_ / "chromium.log"),
            0);
  ASSERT_EQ(Dltsync("detect " + png.string() + " --out " + (dir_ / "uv.csv").string(), dir_ / "detect.txt"), 0);
  std::ifstream in(dir_ / "uv.csv");
  std::stringstream ss;
  ss << in.rdbuf();
  for (int id = 100; id <= 105; ++id)
    EXPECT_NE(ss.str().find(",tag" + std::to_string(id) + ","), std::string::npos) << id;
}

// The PDF sheet, rasterised by poppler (pdftoppm) at 150 dpi and read back by
// libapriltag: the ids it was made for, on A4, at true size (the centres of
// neighbouring tags a plate and a gap apart: 50 mm x 10/8 + 8 mm = 70.5 mm).
TEST_F(VideoPipeline, PdfTagSheetsDecodeToTheirIdsAtTrueSize) {
  const fs::path sheet = dir_ / "sheet.pdf";
  ASSERT_EQ(Dltsync("tags --ids 100:105 --size-mm 50 --out " + sheet.string(), dir_ / "tags.txt"), 0);
  ASSERT_TRUE(fs::exists("/usr/bin/pdftoppm")) << "install poppler-utils (scripts/install-deps.sh)";
  const std::string info = "pdfinfo " + sheet.string() + " > " + (dir_ / "info.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(info.c_str()), 0);
  EXPECT_NE(ReadText(dir_ / "info.txt").find("595.276 x 841.89 pts (A4)"), std::string::npos)
      << ReadText(dir_ / "info.txt");
  const std::string raster =
      "pdftoppm -r 150 -gray -png -singlefile " + sheet.string() + " " + (dir_ / "sheet").string();
  ASSERT_EQ(std::system(raster.c_str()), 0);
  ASSERT_EQ(
      Dltsync("detect " + (dir_ / "sheet.png").string() + " --out " + (dir_ / "uv.csv").string(), dir_ / "detect.txt"),
      0);
  std::map<int, std::array<double, 2>> centre_px;
  std::ifstream in(dir_ / "uv.csv");
  std::string line;
  std::getline(in, line);  // header: frame,time_s,marker,u,v,...
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    std::string frame, time, marker, u, v;
    std::getline(fields, frame, ',');
    std::getline(fields, time, ',');
    std::getline(fields, marker, ',');
    std::getline(fields, u, ',');
    std::getline(fields, v, ',');
    centre_px[std::stoi(marker.substr(3))] = {std::stod(u), std::stod(v)};
  }
  for (int id = 100; id <= 105; ++id) EXPECT_TRUE(centre_px.count(id)) << id;
  ASSERT_TRUE(centre_px.count(100) && centre_px.count(101));
  const double pitch_mm = (centre_px[101][0] - centre_px[100][0]) * 25.4 / 150;
  EXPECT_NEAR(pitch_mm, 70.5, 0.2);
  EXPECT_NEAR(centre_px[101][1], centre_px[100][1], 0.5);
}

}  // namespace
}  // namespace dltsync
