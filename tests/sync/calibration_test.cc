// The calibration's part in the offset: its share of the 95% interval
// (sync/calibration_interval.h) and the joint refinement of the DLTs with
// the timing (sync/calibration_refinement.h), on analytic motion seen by
// synthetic cameras calibrated from noisy control points, against the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "dltsync/core/camera_source.h"
#include "dltsync/dlt/calibrate.h"
#include "dltsync/sync/calibration_interval.h"
#include "dltsync/sync/calibration_refinement.h"
#include "dltsync/sync/offset_bound.h"
#include "dltsync/sync/offset_search.h"
#include "synthetic_motion.h"

namespace dltsync {
namespace {

constexpr double kTrueOffsetS = 0.0123;

// A frame of 24 control points around the bar (as the giant-circles
// object), seen by every camera with frozen image errors of control_px.
struct CalibratedPair {
  std::vector<Dlt> truth, dlts;
  std::vector<std::vector<ControlPointObservation>> control;
  std::vector<CameraData> cams;
};

CalibratedPair MakePair(std::uint32_t seed, double control_px, double moving_px, double duration_s = 4.0,
                        double line_time_s = 0.0) {
  CalibratedPair p;
  p.truth = testing::GymCameras(2);
  std::mt19937 rng(seed);
  for (size_t c = 0; c < 2; ++c) {
    p.control.push_back(testing::ObservedControlFrame(p.truth[c], control_px, &rng));
    const DltCalibration k = CalibrateDlt(p.control[c]);
    EXPECT_TRUE(k.ok()) << k.message;
    p.dlts.push_back(k.dlt);
  }
  const auto motion = [](int m, double t) { return testing::GiantCircleLandmark(m, t, false); };
  p.cams = {testing::SampleCamera(
                "cam1", p.truth[0], motion,
                {.duration_s = duration_s, .noise_px = moving_px, .seed = seed * 7 + 1, .line_time_s = line_time_s}),
            testing::SampleCamera("cam2", p.truth[1], motion,
                                  {.duration_s = duration_s,
                                   .offset_s = kTrueOffsetS,
                                   .noise_px = moving_px,
                                   .seed = seed * 7 + 2,
                                   .line_time_s = line_time_s})};
  return p;
}

// How far DLTs project the moving markers from where the true cameras do,
// px RMS over both cameras and 4 s of the motion.
double ProjectionErrorPx(const std::vector<Dlt>& dlts, const std::vector<Dlt>& truth) {
  double sum_sq = 0.0;
  int n = 0;
  for (size_t c = 0; c < 2; ++c)
    for (int m = 0; m < testing::kNumLandmarks; ++m)
      for (double t = 0.0; t < 4.0; t += 0.1) {
        const Eigen::Vector3d x = testing::GiantCircleLandmark(m, t, false);
        sum_sq += (dlts[c].Project(x) - truth[c].Project(x)).squaredNorm();
        ++n;
      }
  return std::sqrt(sum_sq / n);
}

TEST(ControlPointNoise, IsTheResidualsOverTheirDegreesOfFreedom) {
  const CalibratedPair p = MakePair(3, 0.4, 0.05);
  // 24 points, 48 coordinates, 11 coefficients: the estimate is within 25%.
  for (size_t c = 0; c < 2; ++c) EXPECT_NEAR(ControlPointNoisePx(p.dlts[c], p.control[c]), 0.4, 0.1);
  EXPECT_EQ(ControlPointNoisePx(p.dlts[0], {p.control[0].begin(), p.control[0].begin() + 5}), 0.0);
}

// Frozen control-point errors of 0.5 px against 0.05 px on the moving
// markers: the calibration, not the noise, sets the error. The bootstrap's
// interval alone then misses the truth in most trials; with the
// calibration's share it covers it at about its nominal rate, and the
// share matches the spread of the errors.
TEST(CalibrationInterval, CoversTheTruthWhenTheCalibrationDominates) {
  constexpr int kTrials = 12;
  int covered_without = 0, covered_with = 0;
  double sum_sq_error = 0.0, sum_sq_sigma = 0.0;
  SyncOptions options;
  options.bootstrap_replicates = 200;
  for (int trial = 0; trial < kTrials; ++trial) {
    const CalibratedPair p = MakePair(100 + trial, 0.5, 0.05);
    const CamerasInMemory source(p.cams);
    const SyncResult without = FindOffsets(source, p.dlts, options);
    const CalibrationUncertainty calibration{p.control, {}};
    const SyncResult with = FindOffsets(source, p.dlts, options, &calibration);
    ASSERT_TRUE(without.ok && with.ok) << without.message << with.message;
    ASSERT_TRUE(with.interval_includes_calibration);
    const CameraSync &a = without.cameras[1], &b = with.cameras[1];
    EXPECT_EQ(a.offset_s, b.offset_s);  // the interval changes, not the offset
    EXPECT_GT(b.calibration_sigma_s, 0.0);
    EXPECT_LE(b.ci95_s[0], a.ci95_s[0]);
    EXPECT_GE(b.ci95_s[1], a.ci95_s[1]);
    covered_without += a.ci95_s[0] <= kTrueOffsetS && kTrueOffsetS <= a.ci95_s[1];
    covered_with += b.ci95_s[0] <= kTrueOffsetS && kTrueOffsetS <= b.ci95_s[1];
    sum_sq_error += std::pow(b.offset_s - kTrueOffsetS, 2);
    sum_sq_sigma += std::pow(b.calibration_sigma_s, 2);
  }
  const double ratio = std::sqrt(sum_sq_error / sum_sq_sigma);
  std::printf("covered %d of %d without the calibration's share, %d with; RMS error / RMS share %.2f\n",
              covered_without, kTrials, covered_with, ratio);
  EXPECT_GE(covered_with, kTrials - 2);
  EXPECT_LT(covered_without, covered_with);
  EXPECT_GT(ratio, 0.5);
  EXPECT_LT(ratio, 2.0);
}

// Both line times free (a 15 ms readout over 720 rows), the calibration
// dominating (frozen control-point errors of 0.15 px, the moving markers at
// 0.05 px): a line time takes up part of the calibration's
// error (on a rendered pair at 30 frames/s, 4.7-9.2% high in 4 of 4 trials,
// the bootstrap's interval covering the truth in 1). Its share, from joint
// refinements of recalibrated replicates, is in the line times' intervals
// and the offset's, which then cover the truth at about their nominal rate.
TEST(CalibrationInterval, TheLineTimesIntervalsHoldTheCalibrationsShare) {
  constexpr int kTrials = 3;
  constexpr double kLineTimeS = 0.015 / 720;
  int covered_without = 0, covered_with = 0, offsets_covered = 0;
  SyncOptions options;
  options.bootstrap_replicates = 100;
  options.rate_bootstrap_replicates = 50;  // the joint bootstrap: each a refinement
  options.line_time_s = {NAN};             // both free
  for (int trial = 0; trial < kTrials; ++trial) {
    const CalibratedPair p = MakePair(200 + trial, 0.15, 0.05, 3.0, kLineTimeS);
    const CamerasInMemory source(p.cams);
    const SyncResult without = FindOffsets(source, p.dlts, options);
    const CalibrationUncertainty calibration{p.control, {}};
    const SyncResult with = FindOffsets(source, p.dlts, options, &calibration);
    ASSERT_TRUE(without.ok && with.ok) << without.message << with.message;
    for (int c = 0; c < 2; ++c) {
      const CameraSync &a = without.cameras[c], &b = with.cameras[c];
      EXPECT_EQ(a.line_time_s, b.line_time_s);  // the intervals change, not the estimates
      EXPECT_GT(b.calibration_line_time_sigma_s, 0.0);
      EXPECT_LT(b.line_time_ci95[0], a.line_time_ci95[0]);
      EXPECT_GT(b.line_time_ci95[1], a.line_time_ci95[1]);
      const auto covers = [&](const CameraSync& x) {
        return x.line_time_ci95[0] <= kLineTimeS && kLineTimeS <= x.line_time_ci95[1];
      };
      covered_without += covers(a);
      covered_with += covers(b);
      // So wide a share leaves the line time untrusted, and says why.
      EXPECT_NE(b.line_time_note.find("mostly the calibration's error"), std::string::npos) << b.line_time_note;
      std::printf("trial %d %s: line time %+.2f%% of the truth, share %.2f%%, covered %d without, %d with\n", trial,
                  b.name.c_str(), 100 * (b.line_time_s / kLineTimeS - 1),
                  100 * b.calibration_line_time_sigma_s / kLineTimeS, covers(a), covers(b));
    }
    const CameraSync& b = with.cameras[1];
    EXPECT_GT(b.calibration_sigma_s, 0.0);
    offsets_covered += b.ci95_s[0] <= kTrueOffsetS && kTrueOffsetS <= b.ci95_s[1];
  }
  EXPECT_GE(covered_with, 2 * kTrials - 1);
  EXPECT_LE(covered_without, covered_with);
  EXPECT_GE(offsets_covered, kTrials - 1);
}

// Both line times free with the calibration dominating, as above: the
// answer is one minimum, and with its intervals (left out here) not
// determined, as their calibration's share is wide. The refinement starts
// from it all the same (it needs an unambiguous answer, not a determined
// one), and where its checks keep it, the search from the refined DLTs
// finds line times nearer the truth: the moving markers pin down the part
// of the calibration's error that a line time took up (on the rendered
// 30 frames/s pairs of accuracy.md, 4.9-9.6% off before, 0.3-6.3% after,
// the refinement kept in 3 of 4).
TEST(CalibrationRefinement, MovesTheLineTimesThatTookUpTheCalibrationTowardsTheTruth) {
  constexpr int kTrials = 2;
  constexpr double kLineTimeS = 0.015 / 720;
  SyncOptions options;
  // The estimates only: no intervals (their replicates are most of the
  // time, 5 minutes under the sanitizers), no calibration share.
  options.bootstrap_replicates = 0;
  options.rate_bootstrap_replicates = 0;
  options.line_time_s = {NAN};  // both free
  double sum_sq_before = 0.0, sum_sq_after = 0.0;
  int used = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const CalibratedPair p = MakePair(200 + trial, 0.15, 0.05, 3.0, kLineTimeS);
    const CamerasInMemory source(p.cams);
    const SyncResult found = FindOffsets(source, p.dlts, options);
    ASSERT_TRUE(found.ok && !found.ambiguous) << found.message;
    const CalibrationRefinement r = RefineCalibration(source, p.dlts, p.control, found, options);
    ASSERT_TRUE(r.report.tried);
    if (!r.report.used) continue;
    const SyncResult again = FindOffsets(source, r.dlts, options);
    ASSERT_TRUE(again.ok) << again.message;
    for (int c = 0; c < 2; ++c) {
      sum_sq_before += std::pow(found.cameras[c].line_time_s / kLineTimeS - 1, 2);
      sum_sq_after += std::pow(again.cameras[c].line_time_s / kLineTimeS - 1, 2);
      std::printf("trial %d cam%d: line time %+.2f%% of the truth, refined %+.2f%%\n", trial, c + 1,
                  100 * (found.cameras[c].line_time_s / kLineTimeS - 1),
                  100 * (again.cameras[c].line_time_s / kLineTimeS - 1));
    }
    ++used;
  }
  ASSERT_GE(used, 2);
  EXPECT_LT(sum_sq_after, 0.5 * sum_sq_before);
}

// The bound with the calibration free (offset_bound.h), against the two
// estimators of that problem, on 24 control points with frozen errors of
// 0.5 px and moving markers at 0.05 px: the search with DLTs calibrated from
// the control points alone stands far above it (the moving markers pin the
// DLTs down far better), and the joint refinement, where its checks keep
// it, reaches it. It may go below it: the bound leaves every frame's
// position free, while the splines that the refinement fits to each track
// also use that the motion is smooth (at 0.05 px it stood at 0.5x of the
// bound over all 12 trials).
TEST(CalibrationFreeBound, IsReachedByTheJointRefinementNotByTheCalibrationAlone) {
  const std::vector<Dlt> truth = testing::GymCameras(2);
  const std::vector<BoundTrack> tracks = testing::GiantCircleBoundTracks({0.0, kTrueOffsetS}, 4.0);
  BoundUnknowns unknowns;
  unknowns.calibration = BoundCalibration{{testing::ControlFrame(), testing::ControlFrame()}, {0.5, 0.5}};
  const OffsetBound known = OffsetCramerRaoBound(truth, {0.05, 0.05}, 0, tracks);
  const OffsetBound free = OffsetCramerRaoBound(truth, {0.05, 0.05}, 0, tracks, unknowns);
  ASSERT_TRUE(known.determined && free.determined);
  constexpr int kTrials = 12;
  double sum_sq_calibrated = 0.0, sum_sq_refined = 0.0;
  int refined_used = 0;
  SyncOptions options;
  options.bootstrap_replicates = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const CalibratedPair p = MakePair(200 + trial, 0.5, 0.05);
    const CamerasInMemory source(p.cams);
    const SyncResult calibrated = FindOffsets(source, p.dlts, options);
    ASSERT_TRUE(calibrated.ok) << calibrated.message;
    sum_sq_calibrated += std::pow(calibrated.cameras[1].offset_s - kTrueOffsetS, 2);
    const CalibrationRefinement refinement = RefineCalibration(source, p.dlts, p.control, calibrated, options);
    if (!refinement.report.used) continue;
    const SyncResult refined = FindOffsets(source, refinement.dlts, options);
    ASSERT_TRUE(refined.ok) << refined.message;
    sum_sq_refined += std::pow(refined.cameras[1].offset_s - kTrueOffsetS, 2);
    ++refined_used;
  }
  const double sd = free.offset_sd_s[1], calibrated = std::sqrt(sum_sq_calibrated / kTrials);
  const double refined = std::sqrt(sum_sq_refined / std::max(refined_used, 1));
  std::printf(
      "bound %.4f ms with the cameras known, %.4f ms with the calibration free; RMS error %.4f ms (%.1f x) "
      "calibrated from the control points, %.4f ms (%.1f x) refined jointly (kept in %d of %d)\n",
      1e3 * known.offset_sd_s[1], 1e3 * sd, 1e3 * calibrated, calibrated / sd, 1e3 * refined, refined / sd,
      refined_used, kTrials);
  EXPECT_GT(calibrated, 3.0 * sd);
  ASSERT_GE(refined_used, kTrials / 2);
  EXPECT_GT(refined, 0.25 * sd);
  EXPECT_LT(refined, 2.0 * sd);
}

// The refinement's checks: with moving markers as clean as these (no bias
// of their own), it lowers the held-out DLT error and is kept; the DLTs it
// gives then project closer to the truth's than the linear calibration's.
TEST(CalibrationRefinement, KeepsWhatLowersTheHeldOutErrorAndSaysWhy) {
  const CalibratedPair p = MakePair(7, 0.5, 0.05);
  const CamerasInMemory source(p.cams);
  SyncOptions options;
  const CalibrationUncertainty calibration{p.control, {}};
  const SyncResult found = FindOffsets(source, p.dlts, options, &calibration);
  ASSERT_TRUE(found.ok && found.determined) << found.message;
  const CalibrationRefinement r = RefineCalibration(source, p.dlts, p.control, found, options);
  std::printf("held-out DLT error %.5f -> %.5f m (%+.1f standard errors); %s\n", r.report.held_out_before,
              r.report.held_out_after, r.report.held_out_change_sd, r.report.reason.c_str());
  ASSERT_TRUE(r.report.tried);
  ASSERT_TRUE(r.report.used) << r.report.reason;
  EXPECT_LT(r.report.held_out_after, r.report.held_out_before);
  EXPECT_GT(r.report.image_observations, 1000);
  EXPECT_EQ(r.report.control_points, 24);
  // The moving markers' noise: 0.05 px per coordinate, smoothed by the splines.
  EXPECT_GT(r.report.pixel_sigma_px, 0.005);
  EXPECT_LT(r.report.pixel_sigma_px, 0.06);
  EXPECT_LT(ProjectionErrorPx(r.dlts, p.truth), ProjectionErrorPx(p.dlts, p.truth));
  // A camera without control points: the refinement cannot be checked.
  std::vector<std::vector<ControlPointObservation>> few = p.control;
  few[1].resize(8);
  const CalibrationRefinement unchecked = RefineCalibration(source, p.dlts, few, found, options);
  EXPECT_FALSE(unchecked.report.used);
  EXPECT_FALSE(unchecked.report.reason.empty());
}

// The held-out check (2 folds of the 24 control points) pairs each
// held-out point's error refined and not. Its power is small: a held-out
// point is reconstructed from its own images, whose error both share. Over
// 12 seeds at 0.05, 0.15 and 0.5 px on the control points (0.05 px on the
// moving markers), the refinement brought the DLTs closer to the truth in
// 10 and the offsets closer in most, while the held-out RMS rose in 3 (by
// at most 2.0 standard errors of the paired change). Refusing whatever
// raised it left the offsets' RMS error at 0.011, 0.028 and 0.091 ms;
// refusing only a rise beyond 2 standard errors, at 0.008, 0.009 and 0.008.
// Here seed 402 at 0.15 px: the held-out error rises by 0.65 standard
// errors (3.36 -> 3.41 mm) and the refinement is kept, its DLTs and offset
// nearer the truth (+0.088 -> +0.007 ms). Where cam2's moving markers carry
// an error of their own that the control points do not (its detector
// stretching their rows by 0.6% about row 360: a DLT takes it up as another
// focal length), the refinement follows them away from the control points;
// with those at 0.05 px the held-out error rises by 3.0 standard errors
// (1.12 -> 1.55 mm), and the refinement is refused. (It would have
// mended the offset, which the stretch biases: the check guards the
// calibration, and with it the 3D positions.)
TEST(CalibrationRefinement, RefusesOnlyWhatRaisesTheHeldOutErrorBeyondItsNoise) {
  SyncOptions options;
  options.bootstrap_replicates = 0;
  struct Refined {
    double given_error_s, refined_error_s;
    CalibrationRefinement refinement;
  };
  const auto refine = [&](double stretch, CalibratedPair* p) {
    for (Track& track : p->cams[1].tracks)
      for (TrackSample& s : track.samples) s.v_px = 360.0 + stretch * (s.v_px - 360.0);
    const CamerasInMemory source(p->cams);
    const SyncResult found = FindOffsets(source, p->dlts, options);
    EXPECT_TRUE(found.ok && !found.ambiguous) << found.message;
    Refined out{found.cameras[1].offset_s - kTrueOffsetS, NAN,
                RefineCalibration(source, p->dlts, p->control, found, options)};
    const CalibrationRefinementReport& r = out.refinement.report;
    EXPECT_TRUE(r.tried);
    if (r.used)
      out.refined_error_s = FindOffsets(source, out.refinement.dlts, options).cameras[1].offset_s - kTrueOffsetS;
    std::printf(
        "rows stretched by %.4f: held-out DLT error %.5f -> %.5f m (%+.2f standard errors), offset error "
        "%+.4f -> %+.4f ms; %s\n",
        stretch, r.held_out_before, r.held_out_after, r.held_out_change_sd, 1e3 * out.given_error_s,
        1e3 * out.refined_error_s, r.reason.c_str());
    return out;
  };
  CalibratedPair clean = MakePair(402, 0.15, 0.05);
  const Refined kept = refine(1.0, &clean);
  ASSERT_TRUE(kept.refinement.report.used) << kept.refinement.report.reason;
  EXPECT_GT(kept.refinement.report.held_out_after, kept.refinement.report.held_out_before);
  EXPECT_LT(kept.refinement.report.held_out_change_sd, 2.0);
  EXPECT_LT(ProjectionErrorPx(kept.refinement.dlts, clean.truth), 0.8 * ProjectionErrorPx(clean.dlts, clean.truth));
  EXPECT_LT(std::abs(kept.refined_error_s), 0.2 * std::abs(kept.given_error_s));
  CalibratedPair stretched = MakePair(402, 0.05, 0.05);
  const Refined refused = refine(1.006, &stretched);
  EXPECT_FALSE(refused.refinement.report.used);
  EXPECT_EQ(refused.refinement.report.reason, "the refinement raises the held-out DLT error beyond its noise");
  EXPECT_GT(refused.refinement.report.held_out_change_sd, 2.0);
}

// The calibration's share of a refined answer (calibration_interval.h):
// drawn from the refinement's covariance of the DLTs, far smaller than the
// control points alone give (the moving markers pin the DLTs down), and
// still covering the truth at about the nominal rate, where the DLTs'
// error is most of the interval (0.5 px of frozen control-point error, 0.05
// px of detection noise). Weighted by the smoothed residuals' own noise
// (0.022 px here, against the detections' 0.049), the covariance was too
// small: over 33 trials 24 covered, errors at 1.9 times the intervals'
// sigma; weighted by the detection noise, 31 covered, 1.05 times.
TEST(CalibrationShare, OfRefinedDltsIsTheRefinementsAndCoversTheTruth) {
  constexpr int kTrials = 12;
  SyncOptions options;
  int used = 0, covered = 0;
  double sum_sq_z = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const CalibratedPair p = MakePair(300 + trial, 0.5, 0.05);
    const CamerasInMemory source(p.cams);
    const CalibrationUncertainty given{p.control, {}};
    const SyncResult found = FindOffsets(source, p.dlts, options, &given);
    ASSERT_TRUE(found.ok && !found.ambiguous) << found.message;
    const CalibrationRefinement r = RefineCalibration(source, p.dlts, p.control, found, options);
    if (!r.report.used) continue;
    ASSERT_EQ(r.covariance.rows(), 2 * kDltCoefficients);
    const CalibrationUncertainty refined{p.control, r.covariance};
    const SyncResult again = FindOffsets(source, r.dlts, options, &refined);
    ASSERT_TRUE(again.ok) << again.message;
    const CameraSync& cam = again.cameras[1];
    EXPECT_LT(cam.calibration_sigma_s, 0.25 * found.cameras[1].calibration_sigma_s);
    const double error = cam.offset_s - kTrueOffsetS;
    const double half_width = error > 0 ? cam.offset_s - cam.ci95_s[0] : cam.ci95_s[1] - cam.offset_s;
    const double z = 1.96 * error / half_width;
    std::printf("trial %d: error %+.4f ms, calibration share %.4f ms (%.4f from the control points), z %+.2f\n", trial,
                1e3 * error, 1e3 * cam.calibration_sigma_s, 1e3 * found.cameras[1].calibration_sigma_s, z);
    ++used;
    covered += std::abs(z) < 1.96;
    sum_sq_z += z * z;
  }
  ASSERT_GE(used, kTrials / 2);
  const double rms_z = std::sqrt(sum_sq_z / used);
  std::printf("covered %d of %d, errors at %.2f times the intervals' sigma\n", covered, used, rms_z);
  EXPECT_GE(covered, used - 2);
  EXPECT_GT(rms_z, 0.5);
  EXPECT_LT(rms_z, 1.5);
}

// Given the DLTs alone (no control points), the given DLTs hold the world
// frame and the moving markers refine the rest: on pairs calibrated from
// control points at 0.5 px, where the calibration sets the offset's error,
// the refined offsets come out several times closer to the truth, every
// refinement is kept (its held-out moving markers reproject better), and
// the intervals, which then hold the refinement's covariance, cover it.
// The prior's weight hardly matters: 0.3 and 3 px give offsets within 5 us
// of each other.
TEST(CalibrationRefinement, FromTheGivenDltsAloneMovesTheOffsetsTowardsTheTruth) {
  SyncOptions options;
  options.bootstrap_replicates = 0;
  constexpr int kTrials = 4;
  double sum_sq_given = 0.0, sum_sq_refined = 0.0;
  int covered = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const CalibratedPair p = MakePair(200 + trial, 0.5, 0.05);
    const CamerasInMemory source(p.cams);
    const SyncResult given = FindOffsets(source, p.dlts, options);
    ASSERT_TRUE(given.ok) << given.message;
    sum_sq_given += std::pow(given.cameras[1].offset_s - kTrueOffsetS, 2);
    const CalibrationRefinement refinement = RefineCalibration(source, p.dlts, {}, given, options);
    ASSERT_TRUE(refinement.report.used) << refinement.report.reason;
    EXPECT_LT(refinement.report.held_out_after, refinement.report.held_out_before);
    EXPECT_EQ(refinement.report.control_points, 0);
    EXPECT_EQ(refinement.report.prior_sigma_px, options.dlt_prior_px);
    const CalibrationUncertainty share{std::vector<std::vector<ControlPointObservation>>(2), refinement.covariance};
    const SyncResult refined = FindOffsets(source, refinement.dlts, options, &share);
    ASSERT_TRUE(refined.ok) << refined.message;
    EXPECT_TRUE(refined.interval_includes_calibration);
    const CameraSync& cam = refined.cameras[1];
    sum_sq_refined += std::pow(cam.offset_s - kTrueOffsetS, 2);
    covered += cam.ci95_s[0] <= kTrueOffsetS && kTrueOffsetS <= cam.ci95_s[1];
    if (trial == 0) {
      SyncOptions loose = options, tight = options;
      loose.dlt_prior_px = 3.0;
      tight.dlt_prior_px = 0.3;
      const SyncResult a = FindOffsets(source, RefineCalibration(source, p.dlts, {}, given, loose).dlts, options);
      const SyncResult b = FindOffsets(source, RefineCalibration(source, p.dlts, {}, given, tight).dlts, options);
      EXPECT_NEAR(a.cameras[1].offset_s, b.cameras[1].offset_s, 5e-6);
    }
  }
  const double given_rms = std::sqrt(sum_sq_given / kTrials), refined_rms = std::sqrt(sum_sq_refined / kTrials);
  std::printf("offset RMS error %.4f ms with the given DLTs, %.4f ms refined from them alone; covered %d of %d\n",
              1e3 * given_rms, 1e3 * refined_rms, covered, kTrials);
  EXPECT_LT(refined_rms, given_rms / 4.0);
  EXPECT_EQ(covered, kTrials);
}

}  // namespace
}  // namespace dltsync
