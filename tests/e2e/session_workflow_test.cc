// The session workflow (pipeline/workflow/Snakefile) on three rendered
// trials, one of them broken on purpose (a truncated video): Snakemake runs
// one `dltsync run` per trial on 2 cores; the summary gives each good
// trial's true offset within its interval and the broken trial's message;
// summary.html renders in headless Chromium; touching one trial's video
// reruns that trial only; the Slurm profile passes a dry run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "e2e/shell.h"

namespace dltsync {
namespace {

namespace fs = std::filesystem;
const fs::path kSource = fs::path(DLTSYNC_TEST_DATA_DIR) / ".." / "..";
const fs::path kWorkflow = kSource / "pipeline" / "workflow";

using testing::ReadText;
using testing::Shell;

// RFC 4180 rows (quoted fields may hold commas, quotes and newlines), the
// header's names as keys.
std::vector<std::map<std::string, std::string>> ReadCsv(const fs::path& p) {
  const std::string text = ReadText(p);
  std::vector<std::vector<std::string>> records(1, std::vector<std::string>(1));
  bool quoted = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"')
        records.back().back() += text[++i];
      else if (c == '"')
        quoted = false;
      else
        records.back().back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      records.back().emplace_back();
    } else if (c == '\n') {
      records.emplace_back(1);
    } else if (c != '\r') {
      records.back().back() += c;
    }
  }
  if (records.back().size() == 1 && records.back()[0].empty()) records.pop_back();
  std::vector<std::map<std::string, std::string>> rows;
  for (size_t r = 1; r < records.size(); ++r) {
    std::map<std::string, std::string> row;
    for (size_t k = 0; k < records[0].size() && k < records[r].size(); ++k) row[records[0][k]] = records[r][k];
    rows.push_back(row);
  }
  return rows;
}

// A short scene: the giant circles of the bundled sample, 2 s at qHD.
std::string TrialScene(int seed, double offset_s) {
  nlohmann::json camera = {{"size", {960, 540}},  {"focal_px", 712},    {"look_at", {0.3, 0, 2.7}}, {"fps", 50},
                           {"exposure_s", 0.002}, {"noise_sigma", 1.5}, {"codec", "h264"},          {"crf", 20}};
  nlohmann::json cam1 = camera, cam2 = camera;
  cam1["name"] = "cam1";
  cam1["position"] = {-2.0, -7.0, 2.0};
  cam1["offset_s"] = 0.0;
  cam2["name"] = "cam2";
  cam2["position"] = {3.0, -6.8, 1.8};
  cam2["offset_s"] = offset_s;
  const nlohmann::json scene = {{"seed", seed},
                                {"duration_s", 2.0},
                                {"movement", "giant_circle"},
                                {"background", "textured"},
                                {"body_tag_size_m", 0.2},
                                {"object", {{"kind", "frame"}, {"tag_size_m", 0.22}}},
                                {"cameras", {cam1, cam2}}};
  return scene.dump(1);
}

class SessionWorkflow : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("dltsync_session_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "session");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Renders a trial into session/NAME; its cam2's true offset, s.
  double Render(const std::string& name, int seed, double offset_s) {
    const fs::path scene = dir_ / (name + ".json");
    std::ofstream(scene) << TrialScene(seed, offset_s);
    const fs::path out = dir_ / "session" / name;
    EXPECT_EQ(Shell(std::string(DLTSYNC_BINARY) + " render " + scene.string() + " --out " + out.string(),
                    dir_ / (name + "_render.txt")),
              0);
    return testing::ReadJson(out / "truth.json")["cameras"][1]["offset_s"].get<double>();
  }

  int Snakemake(const std::string& extra, const fs::path& log, const std::string& env = "") {
    return Shell("cd " + (dir_ / "session").string() + " && " + env + "snakemake -s " +
                     (kWorkflow / "Snakefile").string() + " --config dltsync=" + DLTSYNC_BINARY + " " + extra,
                 log);
  }
  fs::path dir_;
};

fs::file_time_type Mtime(const fs::path& p) { return fs::last_write_time(p); }

TEST_F(SessionWorkflow, RunsEachTrialSummarisesAndRerunsOnlyWhatChanged) {
  const double offset_a = Render("a", 11, 0.0053), offset_b = Render("b", 12, 0.0121);
  // The broken trial: a's cam1 and a's cam2 cut to a third (no moov atom).
  const fs::path broken = dir_ / "session" / "broken";
  fs::create_directories(broken);
  fs::copy_file(dir_ / "session" / "a" / "cam1.mp4", broken / "cam1.mp4");
  const std::string cam2 = ReadText(dir_ / "session" / "a" / "cam2.mp4");
  std::ofstream(broken / "cam2.mp4", std::ios::binary) << cam2.substr(0, cam2.size() / 3);
  std::ofstream(dir_ / "session" / "session.csv") << "trial,videos,object,options\n"
                                                     "a,a/cam1.mp4;a/cam2.mp4,a/object.json,\n"
                                                     "broken,broken/cam1.mp4;broken/cam2.mp4,a/object.json,\n"
                                                     "b,b/cam1.mp4;b/cam2.mp4,b/object.json,--max-offset 0.1\n";
  const fs::path log = dir_ / "snakemake.txt";
  ASSERT_EQ(Snakemake("--cores 2", log), 0) << ReadText(log);

  const auto rows = ReadCsv(dir_ / "session" / "summary.csv");
  ASSERT_EQ(rows.size(), 3u);
  const std::map<std::string, double> truth = {{"a", offset_a}, {"b", offset_b}};
  const double frame_s = 1.0 / 50;
  for (const auto& row : rows) {
    const std::string trial = row.at("trial");
    if (trial == "broken") {
      EXPECT_EQ(row.at("exit_status"), "1");
      EXPECT_EQ(row.at("verdict"), "failed");
      EXPECT_NE(row.at("message").find("cam2.mp4"), std::string::npos) << row.at("message");
      EXPECT_TRUE(fs::exists(dir_ / "session" / "trials" / "broken" / "status.json"));
      EXPECT_FALSE(fs::exists(dir_ / "session" / "trials" / "broken" / "run"));
      continue;
    }
    ASSERT_EQ(row.at("exit_status"), "0") << trial << ": " << row.at("message");
    const double offset_s = std::stod(row.at("cam2_offset_ms")) / 1e3;
    EXPECT_NEAR(offset_s, truth.at(trial), frame_s / 20) << trial;
    EXPECT_LE(std::stod(row.at("cam2_ci95_low_ms")) / 1e3, truth.at(trial)) << trial;
    EXPECT_GE(std::stod(row.at("cam2_ci95_high_ms")) / 1e3, truth.at(trial)) << trial;
    EXPECT_EQ(row.at("verdict"), "not-genlocked") << trial;
    EXPECT_GT(std::stod(row.at("dlt_error")), 0.0) << trial;
    EXPECT_LT(std::stod(row.at("dlt_error")), 0.01) << trial;  // m; the sample's is about 2 mm
    EXPECT_GT(std::stoi(row.at("markers_used")), 0) << trial;
    EXPECT_TRUE(fs::exists(dir_ / "session" / row.at("report"))) << trial;
    std::printf("%s: cam2 %+.4f ms (truth %+.4f), DLT error %s m\n", trial.c_str(), offset_s * 1e3,
                truth.at(trial) * 1e3, row.at("dlt_error").c_str());
  }
  EXPECT_EQ(std::count_if(fs::directory_iterator(dir_ / "session" / "trials"), fs::directory_iterator(),
                          [](const fs::directory_entry&) { return true; }),
            3)
      << "no partial folder left";

  // summary.html in a real headless browser (Debian's chromium).
  const fs::path html = dir_ / "session" / "summary.html", dom = dir_ / "dom.html";
  const std::string chromium = testing::HeadlessChromium(dir_ / "chromium-profile");
  ASSERT_EQ(Shell(chromium + " --dump-dom file://" + html.string(), dom, dir_ / "chromium.txt"), 0);
  const std::string page = ReadText(dom);
  for (const char* trial : {"a", "b", "broken"})
    EXPECT_NE(page.find("<tr class=\"" + std::string(trial == std::string("broken") ? "failed" : "") +
                        "\" data-trial=\"" + trial + "\""),
              std::string::npos)
        << trial << "\n"
        << page.substr(0, 3000);
  EXPECT_NE(page.find("<g class=\"point\" data-trial=\"a\""), std::string::npos);
  EXPECT_NE(page.find("id=\"failed\">1<"), std::string::npos);
  const fs::path screenshot = fs::temp_directory_path() / "dltsync_session_summary.png";  // kept, to look at
  EXPECT_EQ(Shell(chromium + " --window-size=1100,900 --screenshot=" + screenshot.string() + " file://" + html.string(),
                  dir_ / "screenshot.txt"),
            0);
  EXPECT_GT(fs::file_size(screenshot), 10000u);
  std::printf("summary.html screenshot: %s\n", screenshot.string().c_str());

  // Touch a's video: a and the summary are redone, nothing else.
  const fs::path trials = dir_ / "session" / "trials";
  const auto b_before = Mtime(trials / "b" / "status.json");
  const auto broken_before = Mtime(trials / "broken" / "status.json");
  const auto a_before = Mtime(trials / "a" / "status.json");
  fs::last_write_time(dir_ / "session" / "a" / "cam1.mp4", fs::file_time_type::clock::now());
  const fs::path rerun_log = dir_ / "rerun.txt";
  ASSERT_EQ(Snakemake("--cores 2", rerun_log), 0) << ReadText(rerun_log);
  EXPECT_NE(Mtime(trials / "a" / "status.json"), a_before);
  EXPECT_EQ(Mtime(trials / "b" / "status.json"), b_before);
  EXPECT_EQ(Mtime(trials / "broken" / "status.json"), broken_before);
  const std::string rerun = ReadText(rerun_log);
  EXPECT_NE(rerun.find("wildcards: trial=a"), std::string::npos) << rerun;
  EXPECT_EQ(rerun.find("wildcards: trial=b"), std::string::npos) << rerun;
  EXPECT_EQ(rerun.find("wildcards: trial=broken"), std::string::npos) << rerun;

  // The Slurm profile: a dry run, then a real run through a stand-in for
  // sbatch that records its arguments and runs the job script here.
  fs::last_write_time(dir_ / "session" / "b" / "cam2.mp4", fs::file_time_type::clock::now());
  const std::string profile = "--profile " + (kWorkflow / "profiles" / "slurm").string();
  const fs::path dry = dir_ / "slurm_dry_run.txt";
  ASSERT_EQ(Snakemake(profile + " --dry-run", dry), 0) << ReadText(dry);
  EXPECT_NE(ReadText(dry).find("wildcards: trial=b"), std::string::npos) << ReadText(dry);
  fs::create_directories(dir_ / "bin");
  std::ofstream(dir_ / "bin" / "sbatch") << "#!/bin/sh\necho \"$@\" >> " << (dir_ / "sbatch_calls.txt").string()
                                         << "\nfor last; do :; done\nsh \"$last\" > /dev/null 2>&1 &\necho 4242\n";
  fs::permissions(dir_ / "bin" / "sbatch", fs::perms::owner_all);
  const fs::path slurm = dir_ / "slurm_run.txt";
  ASSERT_EQ(Snakemake(profile, slurm, "PATH=" + (dir_ / "bin").string() + ":$PATH "), 0) << ReadText(slurm);
  const std::string calls = ReadText(dir_ / "sbatch_calls.txt");
  EXPECT_NE(calls.find("--job-name=dltsync-trial-b --cpus-per-task=2 --mem=1000M --time=30"), std::string::npos)
      << calls;
  EXPECT_EQ(calls.find("trial-a"), std::string::npos) << calls;
  EXPECT_EQ(ReadCsv(dir_ / "session" / "summary.csv").size(), 3u);
}

// A manifest's mistakes stop the workflow before any trial runs, naming the
// line and the column.
TEST_F(SessionWorkflow, AManifestMistakeNamesItsLineAndColumn) {
  for (const char* f : {"c1.mp4", "c2.mp4", "object.json", "dlt.csv"}) std::ofstream(dir_ / "session" / f) << "x";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"t1,c1.mp4;missing.mp4,object.json,,\n", "line 2, column videos: no such file: missing.mp4"},
      {"t1,c1.mp4;c2.mp4,object.json,,\nt1,c1.mp4;c2.mp4,object.json,,\n",
       "line 3, column trial: 't1' is already the trial of line 2"},
      {"t1,c1.mp4,object.json,,\n", "line 2, column videos: give at least two videos"},
      {"t1,c1.mp4;c2.mp4,object.json,0:10,dlt.csv\n", "column dlt: give one calibration source"},
      {"t 1,c1.mp4;c2.mp4,object.json,,\n", "'t 1' is not a folder name"},
  };
  for (const auto& [rows, message] : cases) {
    std::ofstream(dir_ / "session" / "session.csv") << "trial,videos,object,calib_frames,dlt\n" << rows;
    const fs::path log = dir_ / "bad_manifest.txt";
    EXPECT_EQ(Snakemake("--cores 1", log), 1) << rows;
    EXPECT_NE(ReadText(log).find(message), std::string::npos) << ReadText(log);
    EXPECT_FALSE(fs::exists(dir_ / "session" / "trials")) << rows;
  }
}

}  // namespace
}  // namespace dltsync
