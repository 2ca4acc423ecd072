// The offset search's stages one at a time (sync/objective.h, coarse_scan.h,
// slice.h, bootstrap.h, joint_refinement.h, hyperbola.h, genlock.h), on
// analytic motion seen by synthetic cameras with known offsets.
#include <gtest/gtest.h>

#include <cmath>

#include "dltsync/core/camera_source.h"
#include "dltsync/sync/bootstrap.h"
#include "dltsync/sync/camera_loader.h"
#include "dltsync/sync/coarse_scan.h"
#include "dltsync/sync/genlock.h"
#include "dltsync/sync/hyperbola.h"
#include "dltsync/sync/joint_refinement.h"
#include "dltsync/sync/objective.h"
#include "dltsync/sync/slice.h"
#include "synthetic_motion.h"

namespace dltsync {
namespace {

// The objective of FindOffsets over whole recordings, its splines kept alive.
struct TestScene {
  std::vector<CameraData> cams;
  std::vector<Dlt> dlts;
  std::vector<std::shared_ptr<const FittedCamera>> fitted;
  SyncScene scene;
};

// The cameras after the first run at rate (their clocks t_ref = rate t + offset).
std::unique_ptr<TestScene> MakeScene(const std::vector<double>& offsets_s, bool periodic = false, double noise_px = 0.3,
                                     double duration_s = 10.0, double rate = 1.0) {
  auto t = std::make_unique<TestScene>();
  t->dlts = testing::GymCameras(static_cast<int>(offsets_s.size()));
  const auto motion = [periodic](int m, double time) { return testing::GiantCircleLandmark(m, time, periodic); };
  for (size_t c = 0; c < offsets_s.size(); ++c)
    t->cams.push_back(testing::SampleCamera("cam" + std::to_string(c + 1), t->dlts[c], motion,
                                            {.duration_s = duration_s,
                                             .offset_s = offsets_s[c],
                                             .rate = c == 0 ? 1.0 : rate,
                                             .noise_px = noise_px,
                                             .seed = 11u + unsigned(c)}));
  const std::set<std::string> moving = MovingMarkers(t->cams, 2.0);
  for (const CameraData& cam : t->cams) {
    auto fit = std::make_shared<FittedCamera>();
    for (const Track& track : cam.tracks) fit->markers.push_back(track.marker);
    fit->splines = FitTrackSplines(cam, {}, &moving);
    t->fitted.push_back(std::move(fit));
  }
  BuildScene(CamerasInMemory(t->cams), t->cams[0], t->fitted, t->dlts, 0, moving, &t->scene);
  return t;
}

std::vector<int> AllIds(const SyncScene& scene) {
  std::vector<int> ids(scene.points.size());
  for (size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int>(i);
  return ids;
}

TEST(FitHyperbola, RecoversAnExactHyperbolaAndRefusesAFlatOne) {
  const double t0 = 0.0137, sigma = 0.002, k = 0.8;
  std::vector<double> t, r2;
  for (int i = -5; i <= 5; ++i) {
    t.push_back(t0 + 0.001 * i);
    r2.push_back(sigma * sigma + k * k * (t.back() - t0) * (t.back() - t0));
  }
  const HyperbolaFit fit = FitHyperbola(t, r2);
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(fit.t0_s, t0, 1e-12);
  EXPECT_NEAR(fit.sigma, sigma, 1e-9);
  EXPECT_NEAR(fit.k, k, 1e-9);
  std::vector<double> down;
  for (double x : t) down.push_back(1.0 - (x - t0) * (x - t0));
  EXPECT_FALSE(FitHyperbola(t, down).ok);
  EXPECT_FALSE(FitHyperbola(t, std::vector<double>(t.size(), 1.0)).ok);
}

TEST(CoarseScan, ItsLowestMinimumIsWithinAFrameOfTheTruth) {
  const auto t = MakeScene({0.0, 0.0123});
  double lo, hi;
  SyncOptions options;
  ASSERT_TRUE(AllowedOffsets(t->cams[0], t->cams[1], options, &lo, &hi));
  // 500 frames at 50 fps (9.98 s): half of that overlapping.
  EXPECT_NEAR(lo, -4.99, 1e-9);
  EXPECT_NEAR(hi, 4.99, 1e-9);
  options.max_offset_s = 0.5;
  ASSERT_TRUE(AllowedOffsets(t->cams[0], t->cams[1], options, &lo, &hi));
  EXPECT_EQ(lo, -0.5);
  EXPECT_EQ(hi, 0.5);
  CoarseScan scan(lo, hi, 0.02);
  scan.Add(t->scene, CoarsePointIds(t->scene, 100), 1, -kInf, kInf);
  const auto curve = scan.Curve();
  ASSERT_EQ(curve.size(), 51u);
  const std::vector<int> minima = LocalMinima(curve, kMaxCandidates);
  ASSERT_FALSE(minima.empty());
  EXPECT_NEAR(curve[minima.front()].first, 0.0123, 0.02);
}

// Seeds from the fine look around the coarse curve's minima (at most
// kFineMinima), at rate 1 or allowing max_drift.
std::vector<CoarseSeed> FineSeeds(const TestScene& t, const std::vector<int>& ids, double lo, double hi,
                                  double max_drift) {
  CoarseScan scan(lo, hi, 0.02);
  scan.Add(t.scene, ids, 1, -kInf, kInf);
  const auto curve = scan.Curve();
  std::vector<double> minima_s;
  for (int k : LocalMinima(curve, kFineMinima)) minima_s.push_back(curve[k].first);
  FineLook look(t.scene, ids, minima_s, 0.02, lo, hi, max_drift);
  look.Add(t.scene, 1, -kInf, kInf);
  return look.Seeds();
}

TEST(FineLook, FindsTheClockThatTheGridAndRateOneSmear) {
  // cam2's clock 800 ppm fast over 40 s: its local offset moves by 32 ms,
  // 1.6 frames, along the recording.
  const double offset = 0.0123, rate = 1.0008;
  const auto t = MakeScene({0.0, offset}, false, 0.3, 40.0, rate);
  const std::vector<int> ids = CoarsePointIds(t->scene, 100);
  const std::vector<CoarseSeed> at_rate_1 = FineSeeds(*t, ids, -1.0, 1.0, 0.0);
  const std::vector<CoarseSeed> drifting = FineSeeds(*t, ids, -1.0, 1.0, kFineMaxDrift);
  ASSERT_FALSE(at_rate_1.empty());
  ASSERT_FALSE(drifting.empty());
  EXPECT_EQ(at_rate_1.front().map.rate, 1.0);
  // The best seed's clock: the rate to within the drift grid's step (one
  // fine offset, 2.5 ms, over the furthest group's distance from the
  // centre, about 16 s) and the offset at mid-recording to within a frame.
  const CoarseSeed& best = drifting.front();
  EXPECT_NEAR(best.map.rate, rate, 2e-4);
  const ClockMapping truth{offset, rate};
  EXPECT_NEAR(best.map.ToCamera(20.0), truth.ToCamera(20.0), 0.02);
  // Allowing the drift takes out most of R at rate 1, which the drift sets.
  EXPECT_LT(best.r, 0.5 * at_rate_1.front().r);
}

TEST(RankCandidates, AFreeRateIsRefinedThroughTheGroupsToTheClock) {
  const double offset = 0.0123, rate = 1.0008;
  const auto t = MakeScene({0.0, offset}, false, 0.3, 40.0, rate);
  const std::vector<int> ids = CoarsePointIds(t->scene, 100);
  SyncOptions options;
  const auto attach = [](const ClockMapping&, const ClockMapping&, std::string*) { return true; };
  std::vector<OffsetCandidate> fixed, free;
  std::string error;
  ASSERT_TRUE(RankCandidates(t->scene, 1, FineSeeds(*t, ids, -1.0, 1.0, 0.0), ids, options, attach, &fixed, &error))
      << error;
  options.free_rate = true;
  ASSERT_TRUE(
      RankCandidates(t->scene, 1, FineSeeds(*t, ids, -1.0, 1.0, kFineMaxDrift), ids, options, attach, &free, &error))
      << error;
  ASSERT_EQ(free.size(), 1u);
  EXPECT_EQ(fixed.front().rate, 1.0);
  EXPECT_NEAR(free.front().rate, rate, 5e-6);
  EXPECT_NEAR(free.front().offset_s, offset, 2e-4);
  // At the clock, R is the noise's (0.3 px is about 0.4 mm here), far below
  // the best that rate 1 leaves.
  EXPECT_LT(free.front().global_rms_distance, 0.25 * fixed.front().global_rms_distance);
}

TEST(LocalMinima, LowestFirstAndBounded) {
  const std::vector<std::pair<double, double>> curve = {{0, 5}, {1, 2}, {2, 4}, {3, 1}, {4, 3}, {5, 0.5}};
  EXPECT_EQ(LocalMinima(curve, 6), (std::vector<int>{5, 3, 1}));
  EXPECT_EQ(LocalMinima(curve, 2), (std::vector<int>{5, 3}));
}

TEST(FitSlice, TheVertexIsTheOffsetAndAStillSceneSaysSo) {
  const auto t = MakeScene({0.0, 0.0123});
  const std::vector<ClockMapping> maps(2);
  const Slice slice = FitSlice(t->scene, maps, {0, 1}, 1, 0.01, {}, AllIds(t->scene));
  ASSERT_TRUE(slice.note.empty()) << slice.note;
  EXPECT_NEAR(slice.fit.t0_s, 0.0123, 0.0003);
  EXPECT_GE(slice.relative_rise, kMinRise);
  // Far from any marker overlap: no points, and a note that says why.
  const Slice none = FitSlice(t->scene, maps, {0, 1}, 1, 100.0, {}, AllIds(t->scene));
  EXPECT_FALSE(none.note.empty());
}

TEST(RankCandidates, AnExactlyPeriodicMovementGivesSeveral) {
  // The giant circle repeats every 1.6 s exactly: minima 1.6 s apart fit as well.
  const auto t = MakeScene({0.0, 0.0123}, /*periodic=*/true);
  double lo, hi;
  ASSERT_TRUE(AllowedOffsets(t->cams[0], t->cams[1], {}, &lo, &hi));
  CoarseScan scan(lo, hi, 0.02);
  const std::vector<int> ids = CoarsePointIds(t->scene, 100);
  scan.Add(t->scene, ids, 1, -kInf, kInf);
  const auto curve = scan.Curve();
  std::vector<double> minima_s;
  for (int k : LocalMinima(curve, kFineMinima)) minima_s.push_back(curve[k].first);
  FineLook look(t->scene, ids, minima_s, 0.02, lo, hi, 0.0);
  look.Add(t->scene, 1, -kInf, kInf);
  std::vector<OffsetCandidate> candidates;
  std::string error;
  ASSERT_TRUE(RankCandidates(
      t->scene, 1, look.Seeds(), ids, {}, [](const ClockMapping&, const ClockMapping&, std::string*) { return true; },
      &candidates, &error))
      << error;
  ASSERT_GE(candidates.size(), 2u);
  for (const OffsetCandidate& c : candidates) {
    const double cycles = (c.offset_s - 0.0123) / 1.6;
    EXPECT_NEAR(cycles, std::round(cycles), 0.001) << c.offset_s;
  }
}

TEST(BootstrapInterval, CoversTheTruthAndWidensWithNoise) {
  double width[2];
  for (int n = 0; n < 2; ++n) {
    const auto t = MakeScene({0.0, 0.0123}, false, n == 0 ? 0.3 : 1.2);
    const std::vector<ClockMapping> maps(2);
    const Slice slice = FitSlice(t->scene, maps, {0, 1}, 1, 0.0123, {}, AllIds(t->scene));
    ASSERT_TRUE(slice.note.empty()) << slice.note;
    double ci[2];
    ASSERT_TRUE(BootstrapInterval(t->scene, slice, {}, ci));
    EXPECT_LE(ci[0], 0.0123);
    EXPECT_GE(ci[1], 0.0123);
    width[n] = ci[1] - ci[0];
    SyncOptions none;
    none.bootstrap_replicates = 0;
    ASSERT_TRUE(BootstrapInterval(t->scene, slice, none, ci));
    EXPECT_EQ(ci[0], slice.fit.t0_s);
    EXPECT_EQ(ci[1], slice.fit.t0_s);
  }
  EXPECT_GT(width[1], 2.0 * width[0]);
}

TEST(RefineJointly, ThreeCamerasFromHalfAFrameOff) {
  const auto t = MakeScene({0.0, 0.0123, -0.0071});
  std::vector<ClockMapping> maps = {{0.0, 1.0}, {0.0123 + 0.01, 1.0}, {-0.0071 - 0.01, 1.0}};
  std::string message;
  ASSERT_TRUE(RefineJointly(t->scene, {}, &maps, &message)) << message;
  EXPECT_EQ(maps[0].offset_s, 0.0);
  EXPECT_NEAR(maps[1].offset_s, 0.0123, 0.0002);
  EXPECT_NEAR(maps[2].offset_s, -0.0071, 0.0002);
  EXPECT_EQ(maps[1].rate, 1.0) << "the rate stays fixed unless asked";
  int count = 0;
  double weight_sum = 0.0;
  EXPECT_LT(std::sqrt(GlobalR2Sum(t->scene, maps, &count, &weight_sum) / weight_sum), 0.005);
  EXPECT_DOUBLE_EQ(weight_sum, count) << "unweighted rows weigh 1";
  EXPECT_GT(count, 1000);
}

SyncResult TwoCameras(double lo_s, double hi_s, const std::string& note = "") {
  SyncResult r;
  r.ok = true;
  r.cameras.resize(2);
  r.cameras[0].is_reference = true;
  r.cameras[1].name = "cam2";
  r.cameras[1].offset_s = 0.5 * (lo_s + hi_s);
  r.cameras[1].ci95_s[0] = lo_s;
  r.cameras[1].ci95_s[1] = hi_s;
  r.cameras[1].note = note;
  return r;
}

TEST(DecideGenlock, TheVerdictsOfTheInterface) {
  SyncResult inside = TwoCameras(-0.0002, 0.0003);
  DecideGenlock(0.0005, &inside);
  EXPECT_EQ(inside.genlock, GenlockVerdict::kGenlocked) << inside.reason;
  SyncResult outside = TwoCameras(0.0121, 0.0125);
  DecideGenlock(0.0005, &outside);
  EXPECT_EQ(outside.genlock, GenlockVerdict::kNotGenlocked);
  EXPECT_NE(outside.reason.find("cam2 is offset by 12.3"), std::string::npos) << outside.reason;
  SyncResult straddling = TwoCameras(0.0003, 0.0008);
  DecideGenlock(0.0005, &straddling);
  EXPECT_EQ(straddling.genlock, GenlockVerdict::kUndetermined);
  SyncResult ambiguous = TwoCameras(-0.0001, 0.0001, "3 offsets fit nearly as well");
  DecideGenlock(0.0005, &ambiguous);
  EXPECT_EQ(ambiguous.genlock, GenlockVerdict::kUndetermined) << "never genlocked when not pinned down";
  SyncResult failed;
  failed.message = "no marker";
  DecideGenlock(0.0005, &failed);
  EXPECT_EQ(failed.genlock, GenlockVerdict::kUndetermined);
  EXPECT_EQ(failed.reason, "no marker");
}

}  // namespace
}  // namespace dltsync
