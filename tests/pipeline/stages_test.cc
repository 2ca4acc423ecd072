// The pipeline's stages called directly, on points and on the bundled
// sample videos, not through the binary.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <regex>

#include "dltsync/io/html_report.h"
#include "dltsync/io/uv_csv.h"
#include "pipeline/calibrate.h"
#include "pipeline/digitise.h"
#include "pipeline/inputs.h"
#include "pipeline/outputs.h"
#include "pipeline/reconstruct.h"
#include "pipeline/synchronise.h"
#include "synthetic_motion.h"

namespace dltsync {
namespace {

namespace fs = std::filesystem;
const fs::path kSamples = fs::path(DLTSYNC_SOURCE_DIR) / "sample_videos";

// 27 control points on a 2 m cube's lattice, seen standing still in 5 frames.
CalibrationObject Cube() {
  CalibrationObject object;
  object.name = "cube";
  object.units = "m";
  int id = 100;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        object.points.push_back({"tag" + std::to_string(id++), Eigen::Vector3d(i - 1.0, j - 1.0, 0.2 + k)});
  return object;
}

CameraData SeeStill(const std::string& name, const Dlt& dlt, const CalibrationObject& object, double noise_px,
                    unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_px);
  std::vector<DigitisedRow> rows;
  for (int f = 0; f < 5; ++f)
    for (const auto& p : object.points) {
      const Eigen::Vector2d uv = dlt.Project(p.xyz);
      rows.push_back({f, f * 0.02, p.name, uv.x() + noise(rng), uv.y() + noise(rng)});
    }
  CameraData cam;
  DigitisedIssues issues;
  std::string error;
  EXPECT_TRUE(BuildCameraData(name, rows, &cam, &issues, &error)) << error;
  return cam;
}

TEST(CalibrateCameras, RecoversEachCamerasProjection) {
  const auto dlts = testing::GymCameras(2);
  const CalibrationObject object = Cube();
  const std::vector<CameraData> cams = {SeeStill("cam1", dlts[0], object, 0.0, 1),
                                        SeeStill("cam2", dlts[1], object, 0.0, 2)};
  CalibrationResult result;
  std::string error;
  ASSERT_TRUE(CalibrateCameras(object, CamerasInMemory(cams), {}, &result, &error)) << error;
  ASSERT_EQ(result.dlts.size(), 2u);
  for (int c = 0; c < 2; ++c) {
    EXPECT_EQ(result.dlts[c].parameter_count(), 11);
    EXPECT_EQ(result.observations[c].size(), object.points.size());
    for (const auto& p : object.points)
      EXPECT_LT((result.dlts[c].Project(p.xyz) - dlts[c].Project(p.xyz)).norm(), 1e-6) << p.name;
  }
  EXPECT_LT(result.dlt_error.rms_error, 1e-6);
}

TEST(CalibrateCameras, OptionsAndNamesAreChecked) {
  CameraCalibrationOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error));
  o.first_frame = 5;
  o.last_frame = 4;
  EXPECT_FALSE(o.IsValid(&error));
  o = {};
  o.parameters = 13;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("11, 12, 16"), std::string::npos) << error;
  // An object whose names the camera never saw: the camera is named.
  const auto dlts = testing::GymCameras(1);
  CalibrationObject other = Cube();
  const std::vector<CameraData> cams = {SeeStill("cam1", dlts[0], Cube(), 0.0, 1)};
  for (auto& p : other.points) p.name = "x" + p.name;
  CalibrationResult result;
  EXPECT_FALSE(CalibrateCameras(other, CamerasInMemory(cams), {}, &result, &error));
  EXPECT_NE(error.find("cam1: none of the object's 27 points"), std::string::npos) << error;
  EXPECT_EQ(ObjectPointsSeen(Cube(), cams[0]), 27);
}

TEST(CalibrateCameras, FramesOutsideTheRangeAreNotUsed) {
  const auto dlts = testing::GymCameras(1);
  const CalibrationObject object = Cube();
  const std::vector<CameraData> cams = {SeeStill("cam1", dlts[0], object, 0.0, 1)};
  CameraCalibrationOptions o;
  o.first_frame = 10;  // the object is seen in frames 0-4 only
  CalibrationResult result;
  std::string error;
  EXPECT_FALSE(CalibrateCameras(object, CamerasInMemory(cams), o, &result, &error));
  EXPECT_NE(error.find("is seen in the calibration frames 10:"), std::string::npos) << error;
}

// A static control point found in only a few frames is hidden in the others
// and may be cut where found: left out (and said), unless too few would
// remain.
TEST(CalibrateCameras, APointSeenInFewOfTheFramesIsLeftOut) {
  const auto dlts = testing::GymCameras(1);
  for (const size_t points : {27u, 12u}) {
    CalibrationObject object = Cube();
    object.points.resize(points);
    const std::string& intermittent = object.points[4].name;
    std::vector<DigitisedRow> rows;
    for (int f = 0; f < 5; ++f)
      for (const auto& p : object.points) {
        const Eigen::Vector2d uv =
            dlts[0].Project(p.xyz) + (p.name == intermittent ? Eigen::Vector2d(2, 0) : Eigen::Vector2d::Zero());
        if (p.name != intermittent || f < 2) rows.push_back({f, f * 0.02, p.name, uv.x(), uv.y()});
      }
    std::vector<CameraData> cams(1);
    DigitisedIssues issues;
    std::string error;
    ASSERT_TRUE(BuildCameraData("cam1", rows, &cams[0], &issues, &error)) << error;
    CalibrationResult result;
    ASSERT_TRUE(CalibrateCameras(object, CamerasInMemory(cams), {}, &result, &error)) << error;
    ASSERT_EQ(result.warnings.size(), 1u);
    EXPECT_NE(result.warnings[0].find(intermittent + " (2)"), std::string::npos) << result.warnings[0];
    if (points == 27) {
      EXPECT_EQ(result.observations[0].size(), 26u);
      EXPECT_EQ(result.warnings[0].rfind("cam1: left out", 0), 0u) << result.warnings[0];
      EXPECT_LT(result.per_camera[0].rms_reprojection_px, 1e-6);
    } else {
      EXPECT_EQ(result.observations[0].size(), 12u) << "11 would remain: kept";
      EXPECT_EQ(result.warnings[0].rfind("cam1: kept", 0), 0u) << result.warnings[0];
    }
  }
}

std::vector<CameraData> Pair(double offset_s, const std::vector<Dlt>& dlts, double duration_s = 10.0) {
  const auto motion = [](int m, double t) { return testing::GiantCircleLandmark(m, t, false); };
  return {testing::SampleCamera("cam1", dlts[0], motion, {.duration_s = duration_s, .noise_px = 0.3, .seed = 1}),
          testing::SampleCamera("cam2", dlts[1], motion,
                                {.duration_s = duration_s, .offset_s = offset_s, .noise_px = 0.3, .seed = 2})};
}

TEST(Synchronise, FindsTheOffsetAndChecksItsInputs) {
  const auto dlts = testing::GymCameras(2);
  const auto cams = Pair(0.0123, dlts);
  SyncResult result;
  std::string error;
  std::vector<Dlt> used_dlts;
  ASSERT_TRUE(Synchronise(CamerasInMemory(cams), dlts, {}, {}, &result, &used_dlts, &error)) << error;
  EXPECT_NEAR(result.cameras[1].offset_s, 0.0123, 0.0003);
  EXPECT_EQ(result.genlock, GenlockVerdict::kNotGenlocked);
  EXPECT_FALSE(Synchronise(CamerasInMemory(cams), {dlts[0]}, {}, {}, &result, &used_dlts, &error));
  SyncOptions bad;
  bad.tolerance_s = -1;
  EXPECT_FALSE(Synchronise(CamerasInMemory(cams), dlts, {}, bad, &result, &used_dlts, &error));
  EXPECT_NE(error.find("tolerance_s"), std::string::npos) << error;
}

// --refine-calibration auto (the default) tries the joint refinement only
// where the calibration's error has somewhere to hide: distortion terms or
// a free line time (offset_search.h); on and off do as they say.
TEST(Synchronise, AutoRefinesTheCalibrationWhereItHasDistortionTermsOrAFreeLineTime) {
  const auto truth = testing::GymCameras(2);
  const auto cams = Pair(0.0123, truth, 4.0);
  std::mt19937 rng(3);
  std::vector<std::vector<ControlPointObservation>> control;
  std::vector<Dlt> dlts11, dlts12;
  for (const Dlt& dlt : truth) {
    control.push_back(testing::ObservedControlFrame(dlt, 0.3, &rng));
    dlts11.push_back(CalibrateDlt(control.back()).dlt);
    CalibrateOptions twelve;
    twelve.parameters = 12;
    dlts12.push_back(CalibrateDlt(control.back(), twelve).dlt);
  }
  const auto tried = [&](const std::vector<Dlt>& dlts, const SyncOptions& options) {
    SyncResult result;
    std::vector<Dlt> used;
    std::string error;
    EXPECT_TRUE(Synchronise(CamerasInMemory(cams), dlts, control, options, &result, &used, &error)) << error;
    std::printf("%d-parameter DLTs: %s\n", dlts[0].parameter_count(),
                result.calibration.tried ? "refinement tried" : result.calibration.reason.c_str());
    return result.calibration.tried;
  };
  SyncOptions options;
  EXPECT_FALSE(tried(dlts11, options));
  EXPECT_TRUE(tried(dlts12, options));
  SyncOptions line_time_free = options;
  line_time_free.line_time_s = {0.0, std::numeric_limits<double>::quiet_NaN()};
  EXPECT_TRUE(tried(dlts11, line_time_free));
  options.refine_calibration = SyncOptions::Refinement::kOn;
  EXPECT_TRUE(tried(dlts11, options));
  options.refine_calibration = SyncOptions::Refinement::kOff;
  EXPECT_FALSE(tried(dlts12, options));
}

TEST(CheckGenlock, GenlockedCamerasPassAndTheDriftIsLookedAt) {
  const auto dlts = testing::GymCameras(2);
  const auto cams = Pair(0.0, dlts);
  SyncResult whole;
  std::string error;
  std::vector<Dlt> used_dlts;
  ASSERT_TRUE(Synchronise(CamerasInMemory(cams), dlts, {}, {}, &whole, &used_dlts, &error)) << error;
  const GenlockCheck check = CheckGenlock(whole);
  EXPECT_EQ(check.verdict, GenlockVerdict::kGenlocked) << check.reason;
  EXPECT_EQ(check.worst, 1);
  EXPECT_EQ(check.drift.find("too short"), std::string::npos) << check.drift;
}

TEST(CheckGenlock, ADriftingClockIsNotAConstantOffset) {
  // A 1000 ppm fast clock: over 10 s the offset moves by 10 ms. With the
  // rate held at 1 no constant offset fits: the windows say so, and a
  // whole recording that looked genlocked is not; a free rate fits it.
  const auto dlts = testing::GymCameras(2);
  const auto motion = [](int m, double t) { return testing::GiantCircleLandmark(m, t, false); };
  const std::vector<CameraData> cams = {
      testing::SampleCamera("cam1", dlts[0], motion, {.noise_px = 0.3, .seed = 1}),
      testing::SampleCamera("cam2", dlts[1], motion, {.rate = 1.001, .noise_px = 0.3, .seed = 2})};
  SyncResult whole;
  std::string error;
  std::vector<Dlt> used_dlts;
  ASSERT_TRUE(Synchronise(CamerasInMemory(cams), dlts, {}, {}, &whole, &used_dlts, &error)) << error;
  EXPECT_TRUE(whole.offset_moves) << whole.drift;
  EXPECT_NE(whole.drift.find("--rate free"), std::string::npos) << whole.drift;
  SyncResult genlocked_whole = whole;
  genlocked_whole.genlock = GenlockVerdict::kGenlocked;
  const GenlockCheck check = CheckGenlock(genlocked_whole);
  EXPECT_EQ(check.verdict, GenlockVerdict::kNotGenlocked) << check.drift;
  EXPECT_EQ(check.reason, "the offset moves along the recording");
  SyncOptions free_rate;
  free_rate.free_rate = true;
  ASSERT_TRUE(Synchronise(CamerasInMemory(cams), dlts, {}, free_rate, &whole, &used_dlts, &error)) << error;
  EXPECT_FALSE(whole.offset_moves) << whole.drift;
  EXPECT_NEAR(whole.cameras[1].rate, 1.001, 2e-5);
}

// cam1's rows read out over 15 ms (720 rows), given as global: the offset
// found is off by the line time x the markers' row, so it moves where the
// movement rises through the image (1.5 m over the 10 s here), and the
// windows see it. The warning names the line time as well as the rate;
// given the line time, one offset fits.
TEST(Synchronise, ARollingShutterLeftOutIsNamedWhereTheOffsetMoves) {
  const auto dlts = testing::GymCameras(2);
  const auto motion = [](int m, double t) {
    return Eigen::Vector3d(testing::GiantCircleLandmark(m, t, false) + Eigen::Vector3d(0, 0, 0.15 * t));
  };
  const double line_time_s = 0.015 / 720;
  const std::vector<CameraData> cams = {
      testing::SampleCamera("cam1", dlts[0], motion, {.noise_px = 0.3, .seed = 1, .line_time_s = line_time_s}),
      testing::SampleCamera("cam2", dlts[1], motion, {.noise_px = 0.3, .seed = 2})};
  SyncResult r;
  std::string error;
  std::vector<Dlt> used_dlts;
  ASSERT_TRUE(Synchronise(CamerasInMemory(cams), dlts, {}, {}, &r, &used_dlts, &error)) << error;
  EXPECT_TRUE(r.offset_moves) << r.drift;
  EXPECT_NE(r.drift.find("--rate free"), std::string::npos) << r.drift;
  EXPECT_NE(r.drift.find("--line-time free"), std::string::npos) << r.drift;
  SyncOptions given;
  given.line_time_s = {line_time_s, 0.0};
  ASSERT_TRUE(Synchronise(CamerasInMemory(cams), dlts, {}, given, &r, &used_dlts, &error)) << error;
  EXPECT_FALSE(r.offset_moves) << r.drift;
  EXPECT_EQ(r.drift.find("--line-time"), std::string::npos) << r.drift;
}

// 40 s of giant circles, cam2's clock at rate and offset_s.
std::vector<CameraData> LongPair(const std::vector<Dlt>& dlts, double rate, double offset_s, std::uint32_t seed) {
  const auto motion = [](int m, double t) { return testing::GiantCircleLandmark(m, t, false); };
  return {
      testing::SampleCamera("cam1", dlts[0], motion, {.duration_s = 40, .noise_px = 0.3, .seed = seed}),
      testing::SampleCamera("cam2", dlts[1], motion,
                            {.duration_s = 40, .offset_s = offset_s, .rate = rate, .noise_px = 0.3, .seed = seed + 1})};
}

// A free rate, and a sync span of 8 s in 4 windows (so 2 s windows).
SyncOptions LongRecordingOptions() {
  SyncOptions options;
  options.free_rate = true;
  options.sync_span_s = 8.0;
  options.sync_windows = 4;
  options.rate_bootstrap_replicates = 30;
  return options;
}

void ExpectIntervalsCover(const CameraSync& camera, double rate, double offset_s) {
  EXPECT_LE(camera.rate_ci95[0], rate);
  EXPECT_GE(camera.rate_ci95[1], rate);
  EXPECT_LE(camera.ci95_s[0], offset_s);
  EXPECT_GE(camera.ci95_s[1], offset_s);
}

// A recording longer than the sync span: the search sees 4 windows of 2 s
// of 40 s, and the clock comes from the 20 windows of 2 s that cover it.
// cam2's clock runs 200 ppm fast: over 40 s its local offset moves by 8 ms.
TEST(Synchronise, ALongRecordingsClockComesFromWindowsThatCoverIt) {
  const auto dlts = testing::GymCameras(2);
  constexpr double kRate = 1.0002, kOffset = 0.0123;
  const std::vector<CameraData> cams = LongPair(dlts, kRate, kOffset, 1);
  SyncOptions options = LongRecordingOptions();
  SyncResult r;
  std::string error;
  std::vector<Dlt> used_dlts;
  ASSERT_TRUE(Synchronise(CamerasInMemory(cams), dlts, {}, options, &r, &used_dlts, &error)) << error;
  const CameraSync& cam2 = r.cameras[1];
  ASSERT_TRUE(cam2.note.empty()) << cam2.note;
  EXPECT_GE(cam2.clock_windows, 18) << r.drift;
  EXPECT_EQ(cam2.clock_windows + cam2.clock_windows_left_out, 20) << r.drift;
  EXPECT_GE(cam2.clock_scatter, 1.0);
  EXPECT_NEAR(cam2.rate, kRate, 3e-6);
  EXPECT_NEAR(cam2.offset_s, kOffset, 2e-4);
  ExpectIntervalsCover(cam2, kRate, kOffset);
  EXPECT_FALSE(r.offset_moves) << r.drift;
  EXPECT_NE(r.drift.find("20 windows"), std::string::npos) << r.drift;
  // With the rate held at 1 no constant offset fits: the windows say so,
  // and the answer is undetermined, saying by how much it moves (8 ms).
  options.free_rate = false;
  ASSERT_TRUE(Synchronise(CamerasInMemory(cams), dlts, {}, options, &r, &used_dlts, &error)) << error;
  EXPECT_TRUE(r.offset_moves) << r.drift;
  EXPECT_NE(r.drift.find("--rate free"), std::string::npos) << r.drift;
  EXPECT_FALSE(r.determined);
  EXPECT_EQ(r.cameras[1].note.find("no constant offset fits: along the recording the offset moves by 8."), 0u)
      << r.cameras[1].note;
}

// cam2's clock runs 8000 ppm slow (a stand-in for a phone at -960 ppm over
// 5 minutes, bench/results/clock_eval.md): between the search's first and
// last windows (4 of 2 s over 40 s) its offset moves by 240 ms, and the
// coarse scan at rate 1 smears so that the search alone does not pin it
// (at 3000 ppm it still does). Each window searched alone does:
// with a free rate the clock comes from the covering windows cut around the
// line through them; with the rate held at 1 no constant offset fits, and
// the answer says so.
TEST(Synchronise, AClockThatDriftsTooFarForTheSearchIsSeededFromItsWindows) {
  const auto dlts = testing::GymCameras(2);
  constexpr double kRate = 1.0 - 8000e-6, kOffset = -0.0456;
  const std::vector<CameraData> cams = LongPair(dlts, kRate, kOffset, 3);
  SyncOptions options = LongRecordingOptions();
  const SyncResult search = FindOffsets(CamerasInMemory(cams), dlts, options);
  ASSERT_TRUE(search.ok) << search.message;
  ASSERT_FALSE(search.determined) << "the search alone pins it: the case is not the one meant";
  SyncResult r;
  std::string error;
  std::vector<Dlt> used_dlts;
  ASSERT_TRUE(Synchronise(CamerasInMemory(cams), dlts, {}, options, &r, &used_dlts, &error)) << error;
  const CameraSync& cam2 = r.cameras[1];
  ASSERT_TRUE(r.determined) << cam2.note << "; " << r.drift;
  EXPECT_GE(cam2.clock_windows, 15) << r.drift;
  // The search's hyperbola, fitted at another minimum, is not kept.
  EXPECT_TRUE(std::isnan(cam2.sigma) && std::isnan(cam2.k));
  EXPECT_NEAR(cam2.rate, kRate, 2e-5);
  EXPECT_NEAR(cam2.offset_s, kOffset, 1e-3);
  ExpectIntervalsCover(cam2, kRate, kOffset);
  options.free_rate = false;
  ASSERT_TRUE(Synchronise(CamerasInMemory(cams), dlts, {}, options, &r, &used_dlts, &error)) << error;
  EXPECT_FALSE(r.determined);
  EXPECT_NE(r.cameras[1].note.find("no constant offset fits"), std::string::npos) << r.cameras[1].note;
  // The covering windows' line, each window at the time its points pinned
  // it: within 0.1% of the truth (at their centres it was -79xx ppm, 1.3%).
  std::smatch found;
  const std::string note = r.cameras[1].note;
  ASSERT_TRUE(std::regex_search(note, found, std::regex(R"(clock at ([-+0-9.]+) ppm)"))) << note;
  EXPECT_NEAR(std::stod(found[1]), -8000.0, 8.0) << note << "; " << r.drift;
}

TEST(CheckGenlock, AShortRecordingIsNotCutIntoWindows) {
  const auto dlts = testing::GymCameras(2);
  const auto cams = Pair(0.0, dlts, 2.0);
  SyncResult whole;
  std::string error;
  std::vector<Dlt> used_dlts;
  ASSERT_TRUE(Synchronise(CamerasInMemory(cams), dlts, {}, {}, &whole, &used_dlts, &error)) << error;
  const GenlockCheck check = CheckGenlock(whole);
  EXPECT_EQ(check.drift, "recording too short to look for drift in windows");
  EXPECT_EQ(check.verdict, whole.genlock);
}

TEST(Reconstruct, SpooledOrFilledTheLandmarksAreWhereTheyWere) {
  const auto dlts = testing::GymCameras(2);
  const auto cams = Pair(0.0123, dlts, 4.0);
  const std::vector<ClockMapping> mappings = {{0.0, 1.0}, {0.0123, 1.0}};
  for (const bool fill : {false, true}) {
    ReconstructOptions o;
    o.fill_gaps = fill ? 3 : 0;
    ReconstructedPoints points;
    std::string error;
    ASSERT_TRUE(Reconstruct(CamerasInMemory(cams), dlts, mappings, o, &points, &error)) << error;
    EXPECT_EQ(points.points().markers().size(), static_cast<size_t>(testing::kNumLandmarks));
    double worst = 0.0;
    ASSERT_TRUE(points.points().ForEach(
        [&](const TrajectorySample& s) {
          const int m = std::stoi(s.marker.substr(3));
          worst = std::max(worst, (s.point_in_world - testing::GiantCircleLandmark(m, s.time_s, false)).norm());
          return true;
        },
        &error));
    EXPECT_LT(worst, 0.01) << "m, fill " << fill;  // 0.3 px of noise at about 9 m
  }
  ReconstructOptions bad;
  bad.reference = 2;
  ReconstructedPoints points;
  std::string error;
  EXPECT_FALSE(Reconstruct(CamerasInMemory(cams), dlts, mappings, bad, &points, &error));
}

// The splines the sync fitted feed the reconstruction: the same points as
// fitting them again, with the moving markers' splines taken from the cache.
TEST(Reconstruct, UsesTheSyncsSplinesAndGetsTheSamePoints) {
  const auto dlts = testing::GymCameras(2);
  const auto cams = Pair(0.0123, dlts, 4.0);
  TrackSplineCache cache({});
  SyncOptions sync;
  sync.spline_cache = &cache;
  SyncResult result;
  std::string error;
  std::vector<Dlt> used_dlts;
  ASSERT_TRUE(Synchronise(CamerasInMemory(cams), dlts, {}, sync, &result, &used_dlts, &error)) << error;
  EXPECT_EQ(cache.size(), 2u * testing::kNumLandmarks) << "every moving track of both cameras";
  const std::vector<ClockMapping> mappings(result.cameras.begin(), result.cameras.end());
  std::vector<std::vector<TrajectorySample>> got;
  for (TrackSplineCache* c : {static_cast<TrackSplineCache*>(nullptr), &cache}) {
    ReconstructOptions o;
    o.spline_cache = c;
    ReconstructedPoints points;
    ASSERT_TRUE(Reconstruct(CamerasInMemory(cams), dlts, mappings, o, &points, &error)) << error;
    got.emplace_back();
    ASSERT_TRUE(points.points().ForEach(
        [&](const TrajectorySample& p) {
          got.back().push_back(p);
          return true;
        },
        &error));
  }
  EXPECT_EQ(cache.hits(), 2u * testing::kNumLandmarks);
  ASSERT_EQ(got[0].size(), got[1].size());
  for (size_t i = 0; i < got[0].size(); ++i) {
    EXPECT_EQ(got[0][i].point_in_world, got[1][i].point_in_world);
    EXPECT_EQ(got[0][i].rms_distance, got[1][i].rms_distance);
  }
}

TEST(Digitise, TheSampleVideoStreamsFrameByFrame) {
  DigitiseOptions o;
  std::string error;
  ASSERT_TRUE(o.IsValid(&error)) << error;
  long long rows = 0;
  int frames = 0, last_frame = -1;
  DigitiseSummary summary;
  ASSERT_TRUE(Digitise((kSamples / "genlocked" / "cam1.mp4").string(), o,
                       [&](const std::vector<DetectedRow>& frame_rows, std::string*) {
                         ++frames;
                         for (const DetectedRow& d : frame_rows) {
                           EXPECT_GT(d.row.frame, last_frame - 1);
                           EXPECT_EQ(d.row.marker.rfind("tag", 0), 0u);
                           EXPECT_GT(d.decision_margin, 0.0);
                         }
                         if (!frame_rows.empty()) last_frame = frame_rows.front().row.frame;
                         rows += static_cast<long long>(frame_rows.size());
                         return true;
                       },
                       nullptr, &summary, &error))
      << error;
  EXPECT_EQ(frames, 150);
  EXPECT_EQ(summary.stats.frames, 150);
  EXPECT_EQ(rows, summary.detections);
  EXPECT_GT(rows, 150 * 20);
  // A sink that fails stops the work, with its message.
  EXPECT_FALSE(Digitise((kSamples / "genlocked" / "cam1.mp4").string(), o,
                        [](const std::vector<DetectedRow>&, std::string* e) {
                          *e = "disk full";
                          return false;
                        },
                        nullptr, &summary, &error));
  EXPECT_EQ(error, "disk full");
}

// Every tag of one of the AprilTag project's regression photos, every one
// id 0: each is a row, at the corners' centre the AprilTag test expects
// (libapriltag's convention, +0.5 px from ours), and the repeat is told once.
void ExpectEveryTagOfThePhoto(const std::string& base) {
  std::vector<Eigen::Vector2d> expected;
  std::ifstream in(base + ".txt");
  for (std::string line; std::getline(in, line);) {
    double x[8];
    int id;
    if (std::sscanf(line.c_str(), "%d, (%lf %lf), (%lf %lf), (%lf %lf), (%lf %lf)", &id, &x[0], &x[1], &x[2], &x[3],
                    &x[4], &x[5], &x[6], &x[7]) != 9)
      continue;
    expected.emplace_back((x[0] + x[2] + x[4] + x[6]) / 4 - 0.5, (x[1] + x[3] + x[5] + x[7]) / 4 - 0.5);
  }
  ASSERT_GE(expected.size(), 10u);
  std::vector<DetectedRow> rows;
  DigitiseSummary summary;
  std::string error;
  // Default options: a photo is a first frame, searched at full resolution.
  ASSERT_TRUE(Digitise(
      base + ".jpg", {},
      [&](const std::vector<DetectedRow>& frame_rows, std::string*) {
        rows.insert(rows.end(), frame_rows.begin(), frame_rows.end());
        return true;
      },
      nullptr, &summary, &error))
      << error;
  // 46 of the 47, and in the second photo one they do not list (a cube's
  // face left of the one at (56, 347), seen by the first frame's top strip:
  // TagTrackerOptions::first_search_workers); one of theirs is not found.
  EXPECT_LE(rows.size(), expected.size());
  EXPECT_GE(rows.size() + 1, expected.size());
  std::vector<double> distance;
  for (const Eigen::Vector2d& e : expected) {
    double nearest = 1e9;
    for (const DetectedRow& d : rows) nearest = std::min(nearest, (Eigen::Vector2d(d.row.u_px, d.row.v_px) - e).norm());
    if (nearest < 5.0) distance.push_back(nearest);  // the one not found is not a distance
  }
  std::sort(distance.begin(), distance.end());
  EXPECT_LT(distance[distance.size() / 2], 0.5) << "median distance to the expected centres, px";
  RepeatedMarkers repeated;
  std::vector<std::string> markers;
  for (const DetectedRow& d : rows) markers.push_back(d.row.marker);
  repeated.AddFrame(0, markers);
  ASSERT_EQ(repeated.Lines().size(), 1u);
  EXPECT_EQ(repeated.Lines()[0].rfind("tag0: " + std::to_string(rows.size()) + " rows in frame 0", 0), 0u)
      << repeated.Lines()[0];
}

// The AprilTag project's regression photos: 47 tags, every one id 0.
TEST(Digitise, RepeatedIdsAreEveryOneARow) {
  for (const char* photo : {"33369213973_9d9bb4cc96_c", "34085369442_304b6bafd9_c", "34139872896_defdb2f8d9_c"}) {
    SCOPED_TRACE(photo);
    ExpectEveryTagOfThePhoto(std::string(DLTSYNC_TEST_DATA_DIR) + "/realdata/apriltag_photos/" + photo);
  }
}

// With --tag-centres model the summary counts the rows whose tag the
// pattern's fit measured: on the first regression photo 11 of its 12 tags
// when this was written (JPEG, real optics, 2.5 px cells; a fit refused
// keeps libapriltag's corners), the same with auto (the photo's tags share
// one id, so none is tracked and each is fitted as a moving one), and none
// by default (homography).
TEST(Digitise, CountsTheTagsFittedByTheirPattern) {
  const std::string photo =
      std::string(DLTSYNC_TEST_DATA_DIR) + "/realdata/apriltag_photos/33369213973_9d9bb4cc96_c.jpg";
  for (const TagCentres centres : {TagCentres::kHomography, TagCentres::kModel, TagCentres::kModelWhereMoving}) {
    DigitiseOptions options;
    options.tags.detector.centres = centres;
    long long rows = 0;
    DigitiseSummary summary;
    std::string error;
    ASSERT_TRUE(Digitise(
        photo, options,
        [&](const std::vector<DetectedRow>& frame_rows, std::string*) {
          rows += static_cast<long long>(frame_rows.size());
          return true;
        },
        nullptr, &summary, &error))
        << error;
    ASSERT_EQ(rows, 12);
    if (centres == TagCentres::kHomography) {
      EXPECT_EQ(summary.model_fitted, 0);
    } else {
      EXPECT_GE(summary.model_fitted, 9);
      EXPECT_LE(summary.model_fitted, rows);
    }
    EXPECT_EQ(summary.model_carried, 0) << "one frame";
  }
}

TEST(Digitise, OptionsThatCannotGoTogetherAreRefused) {
  DigitiseOptions o;
  std::string error;
  o.aruco = CharucoBoardSpec{};
  o.blobs = BlobTrackerOptions{};
  EXPECT_FALSE(o.IsValid(&error));
  o.blobs.reset();
  o.aruco->dictionary = "DICT_NONE";
  EXPECT_FALSE(o.IsValid(&error));
  o.aruco.reset();
  o.tags.detector.family = "tag99h99";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("tag99h99"), std::string::npos) << error;
  DigitiseSummary summary;
  EXPECT_FALSE(Digitise(
      "/nonexistent.mp4", {}, [](const auto&, std::string*) { return true; }, nullptr, &summary, &error));
}

TEST(Digitise, FieldRowsMapToFrameRowsAndBack) {
  for (int parity : {-1, 0, 1})
    for (double row : {0.0, 10.25, 359.5}) EXPECT_DOUBLE_EQ(FieldRow(FrameRow(row, parity), parity), row);
  EXPECT_DOUBLE_EQ(FrameRow(10.0, 1), 21.0);
  EXPECT_DOUBLE_EQ(FrameRow(10.0, -1), 10.0);
}

TEST(Inputs, TheOutputDirectoryIsCheckedBeforeTheWork) {
  const fs::path dir = fs::path(::testing::TempDir()) / "dltsync_inputs_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string error;
  EXPECT_TRUE(CheckOutputDirectory((dir / "new" / "run").string(), false, &error)) << error;
  EXPECT_FALSE(fs::exists(dir / "new")) << "checked, not made";
  std::ofstream(dir / "a_file") << "x";
  EXPECT_FALSE(CheckOutputDirectory((dir / "a_file" / "run").string(), false, &error));
  std::ofstream(dir / "report.json") << "{}";
  EXPECT_FALSE(CheckOutputDirectory(dir.string(), false, &error));
  EXPECT_NE(error.find("--force"), std::string::npos) << error;
  EXPECT_TRUE(CheckOutputDirectory(dir.string(), true, &error)) << error;
  // A DLT file with the wrong number of lines, and a missing video.
  std::ofstream(dir / "dlt.csv") << "1\n2\n3\n4\n5\n6\n7\n8\n9\n10\n";
  std::vector<Dlt> dlts;
  std::vector<std::string> warnings;
  EXPECT_FALSE(LoadDlts((dir / "dlt.csv").string(), 2, {}, &dlts, &warnings, &error));
  EXPECT_FALSE(ProbeMedia({(dir / "missing.mp4").string()}, &error));
  EXPECT_NE(error.find("missing.mp4"), std::string::npos) << error;
  fs::remove_all(dir);
}

// A 10-minute recording of 15 markers at 100 Hz (60,000 samples a marker)
// and a scan of R over +/-5 minutes, one point a frame: report.html draws
// at most 2,000 samples a marker and a few thousand of the scan, so the page
// stays light; every sample still counts in each marker's RMS.
TEST(RunReport, ATenMinuteRecordingMakesALightPage) {
  std::vector<TrajectorySample> samples;
  for (int k = 0; k < 60000; ++k)
    for (int m = 0; m < 15; ++m)
      samples.push_back({k * 0.01, "tag" + std::to_string(100 + m),
                         Eigen::Vector3d(std::cos(k * 0.004 + m), 0.1 * m, 2.0 + std::sin(k * 0.004 + m)), 0.0003, 2});
  const TrajectoriesInMemory points(samples);
  RunState state;
  state.sync.ok = state.sync.determined = true;
  state.sync.cameras.resize(2);
  state.sync.cameras[0].is_reference = true;
  state.sync.cameras[1].frame_period_s = 0.01;
  for (int i = -30000; i <= 30000; ++i)
    state.sync.cameras[1].curve.emplace_back(i * 0.01, 0.1 + 0.01 * std::abs(i * 0.01));
  state.sync.cameras[1].candidates = {{0.0, 0.1}};
  RunReport report;
  std::string error;
  ASSERT_TRUE(BuildRunReport(state, points, {}, &report, &error)) << error;
  ASSERT_EQ(report.markers.size(), 15u);
  EXPECT_EQ(report.markers[0].points, 60000);
  for (const auto& [marker, drawn] : report.trajectories) EXPECT_LE(drawn.size(), 2000u) << marker;
  const size_t bytes = FormatHtmlReport(report).size();
  EXPECT_LT(bytes, 3'500'000u);
  std::printf("report.html for 10 minutes of 15 markers: %.2f MB\n", bytes / 1e6);
}

}  // namespace
}  // namespace dltsync
