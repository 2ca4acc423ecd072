// libapriltag through our decoder and wrapper finds, in the AprilTag
// project's own regression photos, the tags its test expects at the same
// corners: theirs are in libapriltag's convention, +0.5 px from ours.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "dltsync/detect/apriltag_detector.h"
#include "dltsync/video/video_reader.h"

namespace dltsync {
namespace {

struct Expected {
  int id;
  std::array<Eigen::Vector2d, 4> corners;
};

std::vector<Expected> ReadExpected(const std::string& path) {
  std::vector<Expected> out;
  std::ifstream in(path);
  std::string line;
  const std::regex number(R"([-+]?[0-9]*\.?[0-9]+)");
  while (std::getline(in, line)) {
    std::vector<double> v;
    for (auto it = std::sregex_iterator(line.begin(), line.end(), number); it != std::sregex_iterator(); ++it)
      v.push_back(std::stod(it->str()));
    if (v.size() != 9) continue;
    Expected e;
    e.id = static_cast<int>(v[0]);
    for (int k = 0; k < 4; ++k) e.corners[k] = Eigen::Vector2d(v[1 + 2 * k], v[2 + 2 * k]);
    out.push_back(e);
  }
  return out;
}

class AprilTagPhotos : public ::testing::TestWithParam<const char*> {};

TEST_P(AprilTagPhotos, SameTagsAtTheSameCornersAsTheAprilTagRegressionTest) {
  const std::string base = std::string(DLTSYNC_TEST_DATA_DIR) + "/realdata/apriltag_photos/" + GetParam();
  const auto expected = ReadExpected(base + ".txt");
  ASSERT_FALSE(expected.empty());
  VideoReader reader;
  std::string error;
  ASSERT_TRUE(reader.Open(base + ".jpg", {}, &error)) << error;
  DecodedFrame frame;
  ASSERT_TRUE(reader.Next(&frame)) << reader.error();
  AprilTagOptions options;  // the regression test's settings
  options.quad_decimate = 1.0f;
  options.refine_edges = false;
  options.min_decision_margin = 0.0;
  options.threads = 1;
  options.centres = TagCentres::kHomography;  // libapriltag's corners, as its test has them
  AprilTagDetector detector(options);
  ASSERT_TRUE(detector.ok());
  const auto found = detector.Detect(frame.gray.view);
  // Their test decodes the JPEG with its own decoder and grey conversion; we
  // use FFmpeg's luma. The grey levels differ slightly, so a few corners move
  // by a tenth of a pixel and a marginal tag can come and go: the convention
  // itself is checked by the tags that match to 0.01 px.
  int exact = 0, close = 0;
  for (const Expected& e : expected) {
    double best = 1e9;
    for (const TagDetection& d : found) {
      if (d.id != e.id) continue;
      double worst_corner = 0.0;
      for (int k = 0; k < 4; ++k)
        worst_corner = std::max(worst_corner, (d.corners_px[k] + Eigen::Vector2d(0.5, 0.5) - e.corners[k]).norm());
      best = std::min(best, worst_corner);
    }
    exact += best < 0.01;
    close += best < 0.2;
  }
  std::printf("%s: %zu expected, %zu found, %d within 0.01 px, %d within 0.2 px\n", GetParam(), expected.size(),
              found.size(), exact, close);
  EXPECT_GE(3 * exact, 2 * static_cast<int>(expected.size()));  // 41 of 47 over the three photos
  EXPECT_GE(close, static_cast<int>(expected.size()) - 1);
  EXPECT_LE(std::abs(static_cast<int>(found.size()) - static_cast<int>(expected.size())), 1);

  // Our refinement by edge coverage on real photos (JPEG, uneven light):
  // these tags are small (cells of 1.3-2.5 px, most below its 3 px minimum),
  // so it refines few; those it does move by a fraction of a pixel.
  options.centres = TagCentres::kCoverage;
  AprilTagDetector refining(options);
  const auto refined = refining.Detect(frame.gray.view);
  ASSERT_EQ(refined.size(), found.size());
  int moved = 0;
  double worst_shift = 0.0;
  for (size_t i = 0; i < refined.size(); ++i) {
    if (!refined[i].coverage_refined) continue;
    ++moved;
    worst_shift = std::max(worst_shift, (refined[i].centre_px - found[i].centre_px).norm());
  }
  std::printf("  refined by edge coverage: %d of %zu, centres moved by at most %.3f px\n", moved, found.size(),
              worst_shift);
  EXPECT_LT(worst_shift, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Photos, AprilTagPhotos,
                         ::testing::Values("33369213973_9d9bb4cc96_c", "34085369442_304b6bafd9_c",
                                           "34139872896_defdb2f8d9_c"));

}  // namespace
}  // namespace dltsync
