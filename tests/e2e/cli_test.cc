// The dltsync executable as a user runs it: exit statuses of interface.md,
// messages that name the file, outputs written whole, and the calibrate ->
// sync -> reconstruct chain closing the loop on analytic ground truth.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dltsync/io/dlt_csv.h"
#include "dltsync/io/uv_csv.h"
#include "synthetic_motion.h"

namespace dltsync {
namespace {

namespace fs = std::filesystem;

struct CommandRun {
  int status;
  std::string err, out;
};

CommandRun Dltsync(const std::string& args, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const std::string cmd =
      std::string(DLTSYNC_BINARY) + " " + args + " > " + (dir / "stdout.txt").string() + " 2> " + err.string();
  const int raw = std::system(cmd.c_str());
  const auto text = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, text(err), text(dir / "stdout.txt")};
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("dltsync_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string P(const std::string& name) const { return (dir_ / name).string(); }
  void Write(const std::string& name, const std::string& text) const { std::ofstream(P(name)) << text; }
  fs::path dir_;
};

const std::string kCaliscope = std::string(DLTSYNC_TEST_DATA_DIR) + "/realdata/caliscope/post_optimization/";

TEST_F(Cli, MissingInputFileExitsOneAndNamesIt) {
  const CommandRun r = Dltsync("sync --dlt " + P("nope.csv") + " --uv " + kCaliscope + "cam1_uv.csv --uv " +
                                   kCaliscope + "cam2_uv.csv --out " + P("r.json"),
                               dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("nope.csv"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(P("r.json")));
}

TEST_F(Cli, BadUsageExitsTwo) {
  EXPECT_EQ(Dltsync("sync --dlt x.csv", dir_).status, 2);
  EXPECT_EQ(Dltsync("frobnicate", dir_).status, 2);
  EXPECT_EQ(Dltsync("", dir_).status, 2);
}

TEST_F(Cli, HelpDescribesEveryCommand) {
  EXPECT_EQ(Dltsync("--help", dir_).status, 0);
  std::ifstream in(P("stdout.txt"));
  std::stringstream ss;
  ss << in.rdbuf();
  for (const char* c : {"calibrate", "sync", "reconstruct"}) EXPECT_NE(ss.str().find(c), std::string::npos) << c;
  EXPECT_EQ(Dltsync("sync --help", dir_).status, 0);
}

TEST_F(Cli, MalformedCsvNamesTheLine) {
  Write("bad.csv", "frame,time_s,marker,u,v\n0,0.0,tag1,10,20\n1,0.02,tag1,nan,20\n");
  const CommandRun r = Dltsync("sync --dlt " + kCaliscope + "dlt.csv --uv " + P("bad.csv") + " --uv " + P("bad.csv") +
                                   " --uv " + P("bad.csv") + " --uv " + P("bad.csv") + " --out " + P("r.json"),
                               dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("bad.csv:3"), std::string::npos) << r.err;
  Write("header.csv", "frame,time,marker,u,v\n");
  const CommandRun h = Dltsync("sync --dlt " + kCaliscope + "dlt.csv --uv " + P("header.csv") + " --uv " +
                                   P("header.csv") + " --out " + P("r.json"),
                               dir_);
  EXPECT_EQ(h.status, 1);
  EXPECT_NE(h.err.find("header"), std::string::npos) << h.err;
}

TEST_F(Cli, DltWithTooFewColumnsIsRefused) {
  const CommandRun r = Dltsync("sync --dlt " + kCaliscope + "dlt.csv --uv " + kCaliscope + "cam1_uv.csv --uv " +
                                   kCaliscope + "cam2_uv.csv --out " + P("r.json"),
                               dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("4 camera columns"), std::string::npos) << r.err;
}

// calibrate --model: a camera whose DLT has distortion terms (noiseless
// points), written with 12 or 16 lines; auto recommends and writes 16.
TEST_F(Cli, CalibrateModelWritesTheDistortionTerms) {
  Dlt truth = testing::GymCameras(1)[0];
  truth.distortion_terms = 5;
  truth.D = {4e-8, 1e-14, 0, 2e-6, -1e-6};
  nlohmann::json object = {{"name", "lattice"}, {"units", "m"}, {"points", nlohmann::json::array()}};
  std::vector<DigitisedRow> rows;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d x(-4.0 + 2.0 * i, -1.5 + 1.5 * j, 0.2 + 1.2 * k);
        const std::string name = "p" + std::to_string(object["points"].size());
        object["points"].push_back({{"name", name}, {"xyz", {x.x(), x.y(), x.z()}}});
        const Eigen::Vector2d uv = truth.Project(x);
        rows.push_back({0, 0.0, name, uv.x(), uv.y()});
      }
  std::ofstream(P("object.json")) << object.dump();
  std::ofstream(P("uv.csv")) << FormatUvCsv(rows);
  for (const char* model : {"12", "16", "auto"}) {
    const CommandRun r = Dltsync(std::string("calibrate --object ") + P("object.json") + " --uv " + P("uv.csv") +
                                     " --out " + P("dlt.csv") + " --model " + model,
                                 dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("16: 0.000, 0.000  recommended"), std::string::npos) << r.out;
    std::vector<Dlt> dlts;
    std::string error;
    ASSERT_TRUE(ReadDltCsv(P("dlt.csv"), &dlts, &error)) << error;
    ASSERT_EQ(dlts.size(), 1u);
    EXPECT_EQ(dlts[0].parameter_count(), std::string(model) == "12" ? 12 : 16) << model;
    if (dlts[0].parameter_count() == 16) {
      EXPECT_LT((dlts[0].Project({1.0, 0.5, 3.3}) - truth.Project({1.0, 0.5, 3.3})).norm(), 1e-4);
    }
  }
}

// A run that fails still says how it ended in --status-json, and leaves
// its --out behind no more than before.
TEST_F(Cli, AFailedRunWritesItsStatus) {
  const CommandRun r = Dltsync("run " + P("missing1.mp4") + " " + P("missing2.mp4") + " --dlt " + P("none.csv") +
                                   " --out " + P("out") + " --status-json " + P("status.json"),
                               dir_);
  EXPECT_EQ(r.status, 1);
  std::ifstream in(P("status.json"));
  ASSERT_TRUE(in.good()) << r.err;
  const auto status = nlohmann::json::parse(in);
  EXPECT_EQ(status["exit_status"], 1);
  EXPECT_NE(status["message"].get<std::string>().find("none.csv"), std::string::npos) << status.dump();
  EXPECT_NE(r.err.find(status["message"].get<std::string>()), std::string::npos) << r.err;
  EXPECT_TRUE(status["calibration"].is_null());
  EXPECT_FALSE(fs::exists(P("out")));
}

// Pose2Sim's Calib.toml wherever a DLT is read: sync on the balancing
// trial's keypoints gives the offset the shipped 11-coefficient DLTs give
// (its distortion is slight), and a camera count that does not match is
// named.
TEST_F(Cli, Pose2SimCalibTomlIsReadAsTheDlts) {
  const std::string trial = std::string(DLTSYNC_TEST_DATA_DIR) + "/realdata/pose2sim/S00_BalancingTrial/";
  const std::string uv = " --uv " + trial + "cam1_uv.csv --uv " + trial + "cam2_uv.csv --uv " + trial +
                         "cam3_uv.csv --uv " + trial + "cam4_uv.csv";
  const CommandRun from_csv = Dltsync("sync --dlt " + trial + "dlt.csv" + uv + " --out " + P("csv.json"), dir_);
  ASSERT_EQ(from_csv.status, 0) << from_csv.err;
  const CommandRun from_toml = Dltsync("sync --dlt " + trial + "Calib.toml" + uv + " --out " + P("toml.json"), dir_);
  ASSERT_EQ(from_toml.status, 0) << from_toml.err;
  std::ifstream a(P("csv.json")), b(P("toml.json"));
  const auto csv = nlohmann::json::parse(a), toml = nlohmann::json::parse(b);
  for (size_t c = 1; c < 4; ++c) {
    const double from_dlt = csv["cameras"][c]["offset_s"].get<double>();
    EXPECT_NEAR(toml["cameras"][c]["offset_s"].get<double>(), from_dlt, 0.5e-3) << c;
    std::printf("cam%zu: %+.3f ms from dlt.csv, %+.3f ms from Calib.toml\n", c + 1, from_dlt * 1e3,
                toml["cameras"][c]["offset_s"].get<double>() * 1e3);
  }
  const CommandRun two = Dltsync("sync --dlt " + trial + "Calib.toml --uv " + trial + "cam1_uv.csv --uv " + trial +
                                     "cam2_uv.csv --out " + P("two.json"),
                                 dir_);
  EXPECT_EQ(two.status, 1);
  EXPECT_NE(two.err.find("Calib.toml: holds 4 cameras but 2 cameras were given"), std::string::npos) << two.err;
}

// The DLTs given alone: auto leaves them as given and says why; on refines
// them with themselves as the prior, says so on stdout (the held-out moving
// markers' reprojection, px) and in report.json (world_frame, dlt_prior_px).
TEST_F(Cli, GivenDltsAreRefinedWithThemselvesAsThePriorOnlyWhenAskedFor) {
  const std::string trial = std::string(DLTSYNC_TEST_DATA_DIR) + "/realdata/pose2sim/S00_BalancingTrial/";
  // The trial's first two cameras: their columns of its DLT file.
  std::ifstream four(trial + "dlt.csv");
  std::string line, two;
  while (std::getline(four, line)) two += line.substr(0, line.find(',', line.find(',') + 1)) + "\n";
  Write("dlt2.csv", two);
  const std::string sync =
      "sync --dlt " + P("dlt2.csv") + " --uv " + trial + "cam1_uv.csv --uv " + trial + "cam2_uv.csv --out ";
  const CommandRun as_given = Dltsync(sync + P("auto.json"), dir_);
  ASSERT_EQ(as_given.status, 0) << as_given.err;
  const CommandRun refined = Dltsync(sync + P("on.json") + " --refine-calibration on --dlt-prior-px 2", dir_);
  ASSERT_EQ(refined.status, 0) << refined.err;
  std::ifstream a(P("auto.json")), b(P("on.json"));
  const auto given = nlohmann::json::parse(a)["calibration_refinement"];
  const auto on = nlohmann::json::parse(b)["calibration_refinement"];
  EXPECT_FALSE(given["tried"].get<bool>());
  EXPECT_NE(given["reason"].get<std::string>().find("no control points"), std::string::npos) << given;
  ASSERT_TRUE(on["tried"].get<bool>());
  ASSERT_TRUE(on["used"].get<bool>()) << on;
  EXPECT_EQ(on["world_frame"], "given DLTs");
  EXPECT_EQ(on["dlt_prior_px"].get<double>(), 2.0);
  EXPECT_EQ(on["control_points"].get<int>(), 0);
  EXPECT_GT(on["held_out_dlt_error_before"].get<double>(), 0.0) << "the moving markers' reprojection, px";
  EXPECT_LE(on["held_out_dlt_error_change_sd"].get<double>(), 2.0) << "kept: within the check's noise";
  EXPECT_NE(refined.out.find("the given DLTs as the prior (2 px): held-out moving markers reprojected"),
            std::string::npos)
      << refined.out;
  EXPECT_EQ(as_given.out.find("calibration"), std::string::npos) << as_given.out;
}

// Our digitised CSVs out to DLTdv8's xypts layout and back: the same rows,
// to the 4 decimals both files keep; Argus's needs the images' height.
TEST_F(Cli, ExportedXyptsImportBack) {
  std::vector<DigitisedRow> rows[2];
  for (int c = 0; c < 2; ++c) {
    for (int f = 0; f < 5; ++f)
      for (const char* m : {"tag100", "l_wrist"})
        if ((f + c) % 4 != 1) rows[c].push_back({f, f / 50.0, m, 100.5 + 10 * f + c, 300.25 - 7 * f, 1.0});
    std::ofstream(P("cam" + std::to_string(c + 1) + ".csv")) << FormatUvCsv(rows[c]);
  }
  const CommandRun out = Dltsync("export xypts --uv " + P("cam1.csv") + " --uv " + P("cam2.csv") +
                                     " --convention dltdv8 --out " + P("trialxypts.csv"),
                                 dir_);
  ASSERT_EQ(out.status, 0) << out.err;
  const CommandRun in =
      Dltsync("import xypts " + P("trialxypts.csv") + " --convention dltdv8 --fps 50 --out-dir " + P("back"), dir_);
  ASSERT_EQ(in.status, 0) << in.err;
  for (int c = 0; c < 2; ++c) {
    std::vector<DigitisedRow> back;
    std::string error;
    ASSERT_TRUE(ReadUvCsv(P("back/cam" + std::to_string(c + 1) + "_uv.csv"), {}, &back, &error)) << error;
    ASSERT_EQ(back.size(), rows[c].size());
    std::map<std::pair<int, std::string>, const DigitisedRow*> by_key;
    for (const DigitisedRow& r : back) by_key[{r.frame, r.marker}] = &r;
    for (const DigitisedRow& r : rows[c]) {
      const DigitisedRow* b = by_key[{r.frame, r.marker}];
      ASSERT_NE(b, nullptr) << r.frame << " " << r.marker;
      EXPECT_NEAR(b->u_px, r.u_px, 1e-4);
      EXPECT_NEAR(b->v_px, r.v_px, 1e-4);
    }
  }
  const CommandRun argus =
      Dltsync("export xypts --uv " + P("cam1.csv") + " --convention argus --out " + P("a.csv"), dir_);
  EXPECT_EQ(argus.status, 2);
  EXPECT_NE(argus.err.find("give --height"), std::string::npos) << argus.err;
}

// An exactly periodic movement (a circle every 1.6 s): sync's summary leads
// with "undetermined" and the candidates side by side, none printed as the
// answer with an interval.
TEST_F(Cli, AnUndeterminedOffsetIsPrintedAsItsCandidates) {
  const auto dlts = testing::GymCameras(2);
  std::vector<std::string> uv;
  for (int c = 0; c < 2; ++c) {
    const auto motion = [](int m, double t) { return testing::GiantCircleLandmark(m, t, true); };
    const CameraData cam = testing::SampleCamera(
        "cam", dlts[c], motion, {.duration_s = 6, .offset_s = c ? 0.0137 : 0.0, .noise_px = 0.2, .seed = 7u + c});
    std::vector<DigitisedRow> rows;
    for (const Track& t : cam.tracks)
      for (const TrackSample& s : t.samples) rows.push_back({s.frame, s.time_s, t.marker, s.u_px, s.v_px});
    uv.push_back(P("cam" + std::to_string(c + 1) + "_uv.csv"));
    std::ofstream(uv.back()) << FormatUvCsv(rows);
  }
  {
    std::ofstream dlt(P("dlt.csv"));
    for (int k = 0; k < 11; ++k) dlt << std::setprecision(17) << dlts[0].L[k] << "," << dlts[1].L[k] << "\n";
  }
  const CommandRun s =
      Dltsync("sync --dlt " + P("dlt.csv") + " --uv " + uv[0] + " --uv " + uv[1] + " --out " + P("r.json"), dir_);
  ASSERT_EQ(s.status, 0) << s.err;
  std::ifstream in(P("r.json"));
  const auto report = nlohmann::json::parse(in);
  ASSERT_FALSE(report["determined"].get<bool>()) << s.out;
  const std::string line =
      s.out.substr(s.out.find("cam2:"), s.out.find('\n', s.out.find("cam2:")) - s.out.find("cam2:"));
  EXPECT_EQ(line.rfind("cam2: offset undetermined: ", 0), 0u) << line;
  EXPECT_NE(line.find("candidates, best first:"), std::string::npos) << line;
  EXPECT_EQ(line.find("95% interval"), std::string::npos) << line;
  for (const auto& c : report["candidates"]) {
    char ms[32];
    std::snprintf(ms, sizeof ms, "%+.3f ms", c["offset_s"].get<double>() * 1e3);
    EXPECT_NE(line.find(ms), std::string::npos) << ms << " in " << line;
  }
}

// A phone's rolling shutter (cam1: 30 ms over 720 rows at 30 frames/s)
// beside a global-shutter camera (cam2, its clock offset by offset_s) on
// analytic giant circles: writes the pair's CSVs and DLTs into dir, returns
// sync's --dlt and --uv arguments.
std::string WriteRollingShutterPair(const std::filesystem::path& dir, double offset_s) {
  const auto path = [&](const std::string& name) { return (dir / name).string(); };
  const auto dlts = testing::GymCameras(2);
  const auto motion = [](int m, double t) { return testing::GiantCircleLandmark(m, t, false); };
  std::vector<std::string> uv;
  for (int c = 0; c < 2; ++c) {
    const CameraData cam = testing::SampleCamera("cam", dlts[c], motion,
                                                 {.fps = 30,
                                                  .duration_s = 4,
                                                  .offset_s = c ? offset_s : 0.0,
                                                  .noise_px = 0.3,
                                                  .seed = 17u + c,
                                                  .line_time_s = c ? 0.0 : 0.030 / 720});
    std::vector<DigitisedRow> rows;
    for (const Track& t : cam.tracks)
      for (const TrackSample& s : t.samples) rows.push_back({s.frame, s.time_s, t.marker, s.u_px, s.v_px});
    uv.push_back(path("cam" + std::to_string(c + 1) + "_uv.csv"));
    std::ofstream(uv.back()) << std::setprecision(10) << FormatUvCsv(rows);
  }
  std::ofstream(path("dlt.csv")) << FormatDltCsv(dlts);
  return " --dlt " + path("dlt.csv") + " --uv " + uv[0] + " --uv " + uv[1];
}

// The readout over the rows (R/ROWS) is the same line time as R / ROWS given
// in seconds a row: the same report's line time and the same offset.
TEST_F(Cli, AReadoutOverItsRowsIsTheLineTime) {
  const std::string inputs = WriteRollingShutterPair(dir_, 0.0123);
  const CommandRun a = Dltsync("sync" + inputs + " --line-time 0.03/720,0 --bootstrap 50 --out " + P("a.json"), dir_);
  const CommandRun b =
      Dltsync("sync" + inputs + " --line-time 4.1666666666666665e-05,0 --bootstrap 50 --out " + P("b.json"), dir_);
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  std::ifstream in_a(P("a.json")), in_b(P("b.json"));
  const auto ra = nlohmann::json::parse(in_a), rb = nlohmann::json::parse(in_b);
  EXPECT_DOUBLE_EQ(ra["cameras"][0]["line_time_s"].get<double>(), 0.03 / 720);
  EXPECT_EQ(ra["cameras"][1]["line_time_s"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(ra["offset_s"].get<double>(), rb["offset_s"].get<double>());
  EXPECT_NEAR(ra["offset_s"].get<double>(), 0.0123, 1e-4);
}

// The same pair through sync and reconstruct: --line-time free,0 estimates
// cam1's line time with its interval, prints it, records it in the report,
// and reconstruct takes it from there (the 3D at the stamps).
TEST_F(Cli, ALineTimeEstimatedBySyncIsUsedByReconstruct) {
  const double line_time = 0.030 / 720, offset = 0.0123;
  const auto motion = [](int m, double t) { return testing::GiantCircleLandmark(m, t, false); };
  const std::string inputs = WriteRollingShutterPair(dir_, offset);
  const CommandRun s = Dltsync("sync" + inputs + " --line-time free,0 --out " + P("r.json"), dir_);
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_NE(s.out.find("cam1: line time "), std::string::npos) << s.out;
  std::ifstream in(P("r.json"));
  const auto report = nlohmann::json::parse(in);
  const auto& cam1 = report["cameras"][0];
  ASSERT_TRUE(cam1["line_time_estimated"].get<bool>()) << cam1.dump();
  EXPECT_FALSE(report["cameras"][1]["line_time_estimated"].get<bool>());
  EXPECT_EQ(report["cameras"][1]["line_time_s"].get<double>(), 0.0);
  EXPECT_NEAR(cam1["line_time_s"].get<double>(), line_time, 0.05 * line_time);
  EXPECT_LE(cam1["line_time_ci95"][0].get<double>(), line_time);
  EXPECT_GE(cam1["line_time_ci95"][1].get<double>(), line_time);
  EXPECT_NEAR(report["offset_s"].get<double>(), offset, 1e-4);
  const CommandRun r = Dltsync("reconstruct" + inputs + " --report " + P("r.json") + " --out " + P("p.csv"), dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream points(P("p.csv"));
  std::string line;
  std::getline(points, line);
  double sum_sq = 0.0;
  int n = 0;
  while (std::getline(points, line)) {
    std::stringstream ss(line);
    std::string field[6];
    for (auto& f : field) std::getline(ss, f, ',');
    const Eigen::Vector3d x(std::stod(field[2]), std::stod(field[3]), std::stod(field[4]));
    sum_sq += (x - motion(std::stoi(field[1].substr(3)), std::stod(field[0]))).squaredNorm();
    ++n;
  }
  ASSERT_GT(n, 1000);
  EXPECT_LT(std::sqrt(sum_sq / n), 0.004) << "the 3D is not at the stamps";
}

// Analytic truth through every command: calibrate from a pole frame seen by
// two cameras, sync a giant circle, reconstruct it.
TEST_F(Cli, CalibrateSyncReconstructRecoverTheTruth) {
  const auto dlts = testing::GymCameras(2);
  const double offset_s = 0.0137;
  nlohmann::json object = {{"name", "test-frame"}, {"units", "m"}, {"points", nlohmann::json::array()}};
  std::vector<Eigen::Vector3d> poles;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) poles.emplace_back(-3.0 + 2.0 * i, 1.5 * (k % 2), 0.4 + 1.2 * k);
  for (size_t i = 0; i < poles.size(); ++i)
    object["points"].push_back(
        {{"name", "pole" + std::to_string(i)}, {"xyz", {poles[i].x(), poles[i].y(), poles[i].z()}}});
  std::ofstream(P("object.json")) << object.dump();
  std::vector<std::string> uv;
  for (int c = 0; c < 2; ++c) {
    const auto motion = [](int m, double t) { return testing::GiantCircleLandmark(m, t, false); };
    const CameraData cam = testing::SampleCamera(
        "cam", dlts[c], motion, {.duration_s = 6, .offset_s = c ? offset_s : 0.0, .noise_px = 0.2, .seed = 7u + c});
    std::vector<DigitisedRow> rows;
    for (const Track& t : cam.tracks)
      for (const TrackSample& s : t.samples) rows.push_back({s.frame, s.time_s, t.marker, s.u_px, s.v_px});
    for (size_t i = 0; i < poles.size(); ++i) {
      const Eigen::Vector2d p = dlts[c].Project(poles[i]);
      for (int f = 0; f < 3; ++f) rows.push_back({f, f / 50.0, "pole" + std::to_string(i), p.x(), p.y()});
    }
    uv.push_back(P("cam" + std::to_string(c + 1) + "_uv.csv"));
    std::ofstream(uv.back()) << FormatUvCsv(rows);
  }
  ASSERT_EQ(
      Dltsync("calibrate --object " + P("object.json") + " --uv " + uv[0] + " --uv " + uv[1] + " --out " + P("dlt.csv"),
              dir_)
          .status,
      0);
  std::vector<Dlt> calibrated;
  std::string error;
  ASSERT_TRUE(ReadDltCsv(P("dlt.csv"), &calibrated, &error)) << error;
  for (int c = 0; c < 2; ++c)
    EXPECT_LT((calibrated[c].Project({0.2, 0.1, 2.0}) - dlts[c].Project({0.2, 0.1, 2.0})).norm(), 1e-4);

  const CommandRun s =
      Dltsync("sync --dlt " + P("dlt.csv") + " --uv " + uv[0] + " --uv " + uv[1] + " --out " + P("r.json"), dir_);
  ASSERT_EQ(s.status, 0) << s.err;
  std::ifstream in(P("r.json"));
  const auto report = nlohmann::json::parse(in);
  EXPECT_NEAR(report["offset_s"].get<double>(), offset_s, 0.001);
  for (const char* key : {"reference", "ci95_s", "offset_frames", "rate", "sigma", "k", "genlock", "reason",
                          "tolerance_s", "frames_used", "markers_used", "candidates", "cameras", "curve", "provenance"})
    EXPECT_TRUE(report.contains(key)) << key;
  EXPECT_EQ(report["genlock"], "not-genlocked");

  const CommandRun r = Dltsync("reconstruct --dlt " + P("dlt.csv") + " --uv " + uv[0] + " --uv " + uv[1] +
                                   " --report " + P("r.json") + " --out " + P("points3d.csv"),
                               dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream pts(P("points3d.csv"));
  std::string line;
  std::getline(pts, line);
  EXPECT_EQ(line, "time_s,marker,x,y,z,rms_distance");
  int rows = 0;
  double worst_m = 0.0;
  while (std::getline(pts, line)) {
    std::stringstream ss(line);
    std::string t, m, x, y, z;
    std::getline(ss, t, ','), std::getline(ss, m, ','), std::getline(ss, x, ','), std::getline(ss, y, ',');
    std::getline(ss, z, ',');
    if (m.rfind("tag", 0) != 0) continue;
    const Eigen::Vector3d truth = testing::GiantCircleLandmark(std::stoi(m.substr(3)), std::stod(t), false);
    worst_m = std::max(worst_m, (Eigen::Vector3d(std::stod(x), std::stod(y), std::stod(z)) - truth).norm());
    ++rows;
  }
  EXPECT_GT(rows, 15 * 250);
  EXPECT_LT(worst_m, 0.01);  // 0.2 px of noise at 9 m: millimetres
}

}  // namespace
}  // namespace dltsync
