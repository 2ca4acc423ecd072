// dltsync sync on real data recorded by others (tests/data/realdata, copied
// from shared/realdata with their licences): caliscope's webcams, whose true
// offsets come from capture timestamps, and Pose2Sim's hardware-synchronised
// trial, shifted by dropping frames to make known offsets.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "dltsync/core/camera_source.h"
#include "dltsync/io/dlt_csv.h"
#include "dltsync/io/uv_csv.h"
#include "dltsync/sync/offset_search.h"
#include "pipeline/synchronise.h"

namespace dltsync {
namespace {

const std::string kData = std::string(DLTSYNC_TEST_DATA_DIR) + "/realdata/";

struct Session {
  std::vector<std::vector<DigitisedRow>> rows;
  std::vector<Dlt> dlts;
  std::vector<double> true_offsets_s;
};

Session Load(const std::string& dir) {
  Session s;
  std::string error;
  for (int c = 1; c <= 4; ++c) {
    std::vector<DigitisedRow> rows;
    EXPECT_TRUE(ReadUvCsv(dir + "/cam" + std::to_string(c) + "_uv.csv", {}, &rows, &error)) << error;
    s.rows.push_back(rows);
  }
  EXPECT_TRUE(ReadDltCsv(dir + "/dlt.csv", &s.dlts, &error)) << error;
  std::ifstream in(dir + "/truth.json");
  s.true_offsets_s = nlohmann::json::parse(in)["offsets_s"].get<std::vector<double>>();
  return s;
}

std::vector<CameraData> Build(const std::vector<std::vector<DigitisedRow>>& rows) {
  std::vector<CameraData> cams;
  for (size_t c = 0; c < rows.size(); ++c) {
    CameraData cam;
    DigitisedIssues issues;
    std::string error;
    EXPECT_TRUE(BuildCameraData("cam" + std::to_string(c + 1), rows[c], &cam, &issues, &error)) << error;
    cams.push_back(cam);
  }
  return cams;
}

// The board moves slowly, the webcams capture about 6 frames/s (167 ms) with a
// few ms of jitter: the offsets land within a few tens of ms of the truth.
class Caliscope : public ::testing::TestWithParam<const char*> {};

TEST_P(Caliscope, OffsetsWithinThirtyMillisecondsOfTheTimestamps) {
  const Session s = Load(kData + GetParam());
  const SyncResult r = FindOffsets(CamerasInMemory(Build(s.rows)), s.dlts, {});
  ASSERT_TRUE(r.ok) << r.message;
  for (int c = 1; c < 4; ++c) {
    EXPECT_NEAR(r.cameras[c].offset_s, s.true_offsets_s[c], 0.030) << "cam" << c + 1;
    EXPECT_TRUE(r.cameras[c].note.empty()) << r.cameras[c].note;
  }
  EXPECT_EQ(r.markers_used, 12);
}

INSTANTIATE_TEST_SUITE_P(Sessions, Caliscope,
                         ::testing::Values("caliscope/post_optimization", "caliscope/4_cam_recording"));

// Pose2Sim: noisy OpenPose keypoints of slow balancing at 60 Hz. Dropping the
// first k frames of cam2 makes its true offset +k/60 s. The offset is pinned
// only loosely: the test asks that the interval covers the truth and that the
// verdict is never a false "not genlocked".
class Pose2SimShift : public ::testing::TestWithParam<int> {};

TEST_P(Pose2SimShift, IntervalCoversTheKnownOffset) {
  const int k = GetParam();
  Session s = Load(kData + "pose2sim/S00_BalancingTrial");
  std::vector<DigitisedRow> shifted;
  for (DigitisedRow row : s.rows[1]) {
    if (row.frame < k) continue;
    row.frame -= k;
    row.time_s -= k / 60.0;
    shifted.push_back(row);
  }
  s.rows[1] = shifted;
  const SyncResult r = FindOffsets(CamerasInMemory(Build(s.rows)), s.dlts, {});
  ASSERT_TRUE(r.ok) << r.message;
  const CameraSync& c = r.cameras[1];
  const double truth = k / 60.0;
  EXPECT_NEAR(c.offset_s, truth, 3.0 / 60) << "within 3 frames";
  EXPECT_LE(c.ci95_s[0], truth);
  EXPECT_GE(c.ci95_s[1], truth);
  if (k == 0) {
    EXPECT_NE(r.genlock, GenlockVerdict::kNotGenlocked) << r.reason;
  }
}

INSTANTIATE_TEST_SUITE_P(DroppedFrames, Pose2SimShift, ::testing::Values(0, 7, 20));

// Pose2Sim's cameras 3 and 4, cam4's first 3 frames dropped (truth +50 ms):
// with the given DLTs the search settles 2 frames off (+83.9 ms, its
// interval not covering the truth); the DLTs refined with themselves as the
// prior (--refine-calibration on, no control points) move it to another
// minimum, within 5 ms of the truth, and the interval then covers it.
TEST(Pose2SimRefined, TheGivenDltsAsThePriorMoveTheOffsetToTheTruthsMinimum) {
  Session s = Load(kData + "pose2sim/S00_BalancingTrial");
  constexpr int kDropped = 3;
  std::vector<DigitisedRow> shifted;
  for (DigitisedRow row : s.rows[3]) {
    if (row.frame < kDropped) continue;
    row.frame -= kDropped;
    row.time_s -= kDropped / 60.0;
    row.weight = 1.0;
    shifted.push_back(row);
  }
  std::vector<DigitisedRow> reference = s.rows[2];
  for (DigitisedRow& row : reference) row.weight = 1.0;
  const std::vector<CameraData> data = Build({reference, shifted});
  const CamerasInMemory cameras(data);
  const std::vector<Dlt> dlts = {s.dlts[2], s.dlts[3]};
  const double truth = kDropped / 60.0;
  SyncOptions options;
  SyncResult given, refined;
  std::vector<Dlt> used;
  std::string error;
  options.refine_calibration = SyncOptions::Refinement::kOff;
  ASSERT_TRUE(Synchronise(cameras, dlts, {}, options, &given, &used, &error)) << error;
  EXPECT_GT(std::abs(given.cameras[1].offset_s - truth), 1.5 / 60) << "the given DLTs' answer, frames off";
  options.refine_calibration = SyncOptions::Refinement::kOn;
  ASSERT_TRUE(Synchronise(cameras, dlts, {}, options, &refined, &used, &error)) << error;
  ASSERT_TRUE(refined.calibration.used) << refined.calibration.reason;
  EXPECT_TRUE(refined.calibration.moved_minimum);
  EXPECT_LT(refined.calibration.held_out_after, refined.calibration.held_out_before);
  const CameraSync& c = refined.cameras[1];
  EXPECT_NEAR(c.offset_s, truth, 0.005);
  EXPECT_LE(c.ci95_s[0], truth);
  EXPECT_GE(c.ci95_s[1], truth);
  EXPECT_TRUE(refined.interval_includes_calibration);
}

}  // namespace
}  // namespace dltsync
