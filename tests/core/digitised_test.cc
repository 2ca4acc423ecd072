#include "dltsync/core/digitised.h"

#include <gtest/gtest.h>

#include "dltsync/core/check.h"

namespace dltsync {
namespace {

TEST(BuildCameraData, DuplicatedMarkerIsLeftOutOfThatFrameOnly) {
  const std::vector<DigitisedRow> rows = {{0, 0.00, "tag1", 1, 2}, {0, 0.00, "tag2", 3, 4},  {1, 0.02, "tag1", 5, 6},
                                          {1, 0.02, "tag1", 7, 8}, {2, 0.04, "tag1", 9, 10}, {3, 0.061, "tag2", 1, 1}};
  CameraData cam;
  DigitisedIssues issues;
  std::string error;
  ASSERT_TRUE(BuildCameraData("cam1", rows, &cam, &issues, &error)) << error;
  ASSERT_EQ(issues.duplicates.size(), 1u);
  EXPECT_EQ(issues.duplicates[0], std::make_pair(std::string("tag1"), 1));
  const Track* t = cam.Find("tag1");
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(t->samples.size(), 2u);
  EXPECT_EQ(t->samples[1].frame, 2);
  EXPECT_EQ(cam.Find("tag3"), nullptr);
  EXPECT_DOUBLE_EQ(cam.frame_period_s, 0.02);
  EXPECT_DOUBLE_EQ(cam.last_time_s, 0.061);
}

TEST(BuildCameraData, TimesThatGoBackwardsAreAnError) {
  const std::vector<DigitisedRow> rows = {{0, 0.04, "tag1", 1, 2}, {1, 0.02, "tag1", 1, 2}};
  CameraData cam;
  DigitisedIssues issues;
  std::string error;
  EXPECT_FALSE(BuildCameraData("cam1", rows, &cam, &issues, &error));
  EXPECT_NE(error.find("frame 1"), std::string::npos) << error;
  EXPECT_FALSE(BuildCameraData("cam1", {}, &cam, &issues, &error));
  const std::vector<DigitisedRow> clash = {{0, 0.0, "tag1", 1, 2}, {0, 0.5, "tag2", 1, 2}};
  EXPECT_FALSE(BuildCameraData("cam1", clash, &cam, &issues, &error));
}

}  // namespace
}  // namespace dltsync

namespace dltsync {
namespace {

// A precondition broken by the caller is a programming error: it throws,
// naming the file, the line and the condition (core/check.h).
TEST(Check, ABrokenPreconditionThrowsWithWhereAndWhat) {
  const auto broken = [] { DLTSYNC_CHECK(1 + 1 == 3) << "arithmetic " << 42; };
  try {
    broken();
    FAIL() << "no throw";
  } catch (const CheckError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("digitised_test.cc:"), std::string::npos) << what;
    EXPECT_NE(what.find("1 + 1 == 3"), std::string::npos) << what;
    EXPECT_NE(what.find("arithmetic 42"), std::string::npos) << what;
  }
  EXPECT_NO_THROW([] { DLTSYNC_CHECK(2 + 2 == 4) << "never formatted"; }());
}

}  // namespace
}  // namespace dltsync
