// report.html in headless Chromium for an answer the run cannot give: an
// exactly periodic movement (a circle every 1.5 s) whose R has three equal
// minima. The page must show the candidates side by side, each with its R,
// and no offset as the answer (and the reference's rolling shutter as
// given); its script must run to the end without a console message, draw
// the 3D view, and hold at a phone's width.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "dltsync/io/html_report.h"
#include "e2e/shell.h"

namespace dltsync {
namespace {

namespace fs = std::filesystem;

RunReport PeriodicRun() {
  RunReport r;
  r.units = "m";
  SyncResult& s = r.sync;
  s.ok = true;
  s.cameras.resize(2);
  s.cameras[0].name = "cam1";
  s.cameras[0].is_reference = true;
  s.cameras[0].line_time_s = 2.1e-5;  // a phone's rolling shutter, given
  CameraSync& cam2 = s.cameras[1];
  cam2.name = "cam2";
  cam2.frame_period_s = 0.02;
  for (double t = -2.0; t <= 2.0; t += 0.02)
    cam2.curve.emplace_back(t, 0.0005 + 0.3 * std::abs(std::sin(M_PI * t / 1.5)));
  cam2.candidates = {{-1.5, 0.00051}, {0.0, 0.00052}, {1.5, 0.00053}};
  cam2.note = "3 offsets fit nearly as well (the movement repeats)";
  s.genlock = GenlockVerdict::kUndetermined;
  s.reason = "cam2: 3 offsets fit nearly as well";
  s.ambiguous = true;
  s.frames_used = 300;
  s.markers_used = 2;
  for (int m = 0; m < 2; ++m) {
    const std::string name = "tag" + std::to_string(100 + m);
    r.markers.push_back({name, m ? "l_ankle" : "l_wrist", 300, 0.0004});
    for (int k = 0; k < 300; ++k) {
      const double t = k * 0.02, a = 2 * M_PI * t / 1.5, radius = 0.6 + 0.8 * m;
      r.trajectories[name].push_back({t, radius * std::cos(a), 0.0, 2.5 + radius * std::sin(a), 0.0004});
    }
  }
  r.segments = {{"tag100", "tag101"}};
  r.object_points = {{"tag0", {-1.0, 0.0, 0.5}}, {"tag1", {1.0, 0.0, 0.5}}, {"tag2", {0.0, 0.5, 1.5}}};
  r.placements = {{"cam1", {-2.0, -7.0, 2.0}, {0.28, 0.96, 0.0}}, {"cam2", {3.0, -6.8, 1.8}, {-0.4, 0.92, 0.0}}};
  return r;
}

TEST(ReportPage, AnUndeterminedAnswerShowsItsCandidatesAndNoOffset) {
  ASSERT_TRUE(fs::exists("/usr/bin/chromium")) << "install chromium (scripts/install-deps.sh)";
  const fs::path dir = fs::temp_directory_path() / "dltsync_report_page";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path html = dir / "report.html";
  std::ofstream(html) << FormatHtmlReport(PeriodicRun());
  const std::string chromium = testing::HeadlessChromium(dir / "profile");
  ASSERT_EQ(testing::Shell(chromium + " --dump-dom file://" + html.string(), dir / "dom.html", dir / "chromium.log"),
            0);
  const std::string page = testing::ReadText(dir / "dom.html");
  // What the page shows (its scripts, also in the DOM, hold every phrase).
  const size_t main_at = page.find("<main>");
  ASSERT_NE(main_at, std::string::npos);
  const std::string shown = page.substr(main_at, page.find("</main>") - main_at);
  EXPECT_NE(page.find("data-status=\"ok\""), std::string::npos) << page.substr(0, 2000);
  EXPECT_TRUE(testing::ConsoleMessages(testing::ReadText(dir / "chromium.log")).empty());
  EXPECT_GT(testing::ViewPixels(page), 500);
  EXPECT_NE(shown.find("undetermined: cam2: 3 offsets fit nearly as well"), std::string::npos);
  EXPECT_NE(shown.find("rolling shutter: line time 21.000 µs a row (given)"), std::string::npos);
  EXPECT_EQ(shown.find("id=\"offset-ms\""), std::string::npos) << "an undetermined offset shown as the answer";
  EXPECT_EQ(shown.find("95% interval"), std::string::npos);
  for (const char* candidate :
       {"-1500.000 ms · R 0.0005100 m", "+0.000 ms · R 0.0005200 m", "+1500.000 ms · R 0.0005300 m"})
    EXPECT_NE(shown.find("<span class=\"candidate\">" + std::string(candidate) + "</span>"), std::string::npos)
        << candidate;
  const fs::path png = dir / "report-390.png";
  EXPECT_EQ(testing::Shell(chromium + " --hide-scrollbars --window-size=390,3000 --screenshot=" + png.string() +
                               " file://" + html.string(),
                           dir / "screenshot.log"),
            0);
  EXPECT_GT(fs::file_size(png), 20000u);
  std::printf("report.html screenshot: %s\n", png.string().c_str());
}

}  // namespace
}  // namespace dltsync
