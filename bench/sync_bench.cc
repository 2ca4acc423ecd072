// Benchmarks of the numeric core: spline fitting and evaluation, one point's
// reconstruction, one evaluation of R, and the whole offset search (2 cameras, 15 markers, 500
// frames at 50 fps, a 2-second range of offsets), with and without the
// bootstrap interval, and the whole of `dltsync sync --object` on that pair
// calibrated from noisy control points, with and without the joint
// refinement of the DLTs. Run: build/bench/sync_bench
#include <benchmark/benchmark.h>

#include "dltsync/core/camera_source.h"
#include "dltsync/dlt/reconstruct.h"
#include "dltsync/spline/quintic_spline.h"
#include "dltsync/sync/offset_search.h"
#include "pipeline/synchronise.h"
#include "synthetic_motion.h"

namespace dltsync {
namespace {

std::vector<CameraData> TwoCameras(std::vector<Dlt>* dlts) {
  *dlts = testing::GymCameras(2);
  const auto motion = [](int m, double t) { return testing::GiantCircleLandmark(m, t, false); };
  return {testing::SampleCamera("cam1", (*dlts)[0], motion, {.noise_px = 0.3, .seed = 1}),
          testing::SampleCamera("cam2", (*dlts)[1], motion, {.offset_s = 0.0123, .noise_px = 0.3, .seed = 2})};
}

void BM_SplineFitGcv500(benchmark::State& state) {
  std::vector<Dlt> dlts;
  const auto cams = TwoCameras(&dlts);
  std::vector<double> t, u;
  for (const auto& s : cams[0].tracks[0].samples) t.push_back(s.time_s), u.push_back(s.u_px);
  for (auto _ : state) benchmark::DoNotOptimize(QuinticSpline::Fit(t, u, SplineOptions{}));
}
BENCHMARK(BM_SplineFitGcv500)->Unit(benchmark::kMicrosecond);

void BM_SplineEvaluate(benchmark::State& state) {
  std::vector<Dlt> dlts;
  const auto cams = TwoCameras(&dlts);
  std::vector<double> t, u;
  for (const auto& s : cams[0].tracks[0].samples) t.push_back(s.time_s), u.push_back(s.u_px);
  const auto spline = *QuinticSpline::Fit(t, u, SplineOptions{});
  double x = 0.0;
  for (auto _ : state) {
    double v, d;
    spline.EvaluateWithSlope(x, &v, &d);
    benchmark::DoNotOptimize(v);
    x += 0.00731;
    if (x > 9.9) x = 0.0;
  }
}
BENCHMARK(BM_SplineEvaluate);

void BM_ReconstructTwoCameras(benchmark::State& state) {
  const auto dlts = testing::GymCameras(2);
  const Eigen::Vector3d p(0.1, 0.2, 1.9);
  const Eigen::Vector2d a = dlts[0].Project(p), b = dlts[1].Project(p);
  const CameraObservation obs[2] = {{&dlts[0], a.x(), a.y()}, {&dlts[1], b.x() + 0.3, b.y()}};
  for (auto _ : state) {
    Eigen::Vector3d x;
    double r2;
    benchmark::DoNotOptimize(ReconstructPointFast(obs, &x, &r2));
  }
}
BENCHMARK(BM_ReconstructTwoCameras);

// One evaluation of R (eq. 5): every reference point (15 markers x 500
// frames) reconstructed from both cameras' splines at a candidate offset.
void BM_RmsDistanceEvaluation(benchmark::State& state) {
  std::vector<Dlt> dlts;
  const auto cams = TwoCameras(&dlts);
  const RmsDistanceFunction rms(cams, dlts, SyncOptions{});
  double offset = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(rms({0.0, offset}));
    offset += 1e-4;
    if (offset > 0.05) offset = 0.0;
  }
  state.counters["points"] = rms.points();
}
BENCHMARK(BM_RmsDistanceEvaluation)->Unit(benchmark::kMicrosecond);

void BM_FindOffsets(benchmark::State& state) {
  std::vector<Dlt> dlts;
  const auto cams = TwoCameras(&dlts);
  SyncOptions options;
  options.max_offset_s = 1.0;  // a 2-second range
  options.bootstrap_replicates = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(FindOffsets(CamerasInMemory(cams), dlts, options));
}
BENCHMARK(BM_FindOffsets)->Arg(0)->Arg(400)->Unit(benchmark::kMillisecond);

// The pair as `sync --object` gets it: each camera calibrated (11
// parameters) from the 24-point control frame, whose image positions are
// off by a frozen 0.3 px, the calibration's error then above the moving
// markers' noise. Arg 0: Synchronise as `sync --object` runs it (the search
// with the calibration's share in its intervals, 40 recalibrated
// replicates, and the drift windows); Arg 1: with --refine-calibration on
// (the joint refinement of the DLTs with the timing, then the search again
// from the refined DLTs where it is kept).
// Synchronise on the pair with `dlts` (and `control`, which may be empty),
// the refinement on where state.range(0) is 1.
void MeasureSynchronise(benchmark::State& state, const std::vector<Dlt>& dlts,
                        const std::vector<std::vector<ControlPointObservation>>& control, const CameraSource& source) {
  SyncOptions options;
  options.max_offset_s = 1.0;
  options.refine_calibration = state.range(0) == 1 ? SyncOptions::Refinement::kOn : SyncOptions::Refinement::kOff;
  SyncResult result;
  for (auto _ : state) {
    std::vector<Dlt> used;
    std::string error;
    if (!Synchronise(source, dlts, control, options, &result, &used, &error)) state.SkipWithError(error.c_str());
  }
  state.counters["refined"] = result.calibration.used;
  state.SetLabel(result.calibration.reason);
}

void BM_SynchroniseWithControlPoints(benchmark::State& state) {
  std::vector<Dlt> truth;
  const auto cams = TwoCameras(&truth);
  std::mt19937 rng(5);
  std::vector<std::vector<ControlPointObservation>> control;
  std::vector<Dlt> dlts;
  for (const Dlt& dlt : truth) {
    control.push_back(testing::ObservedControlFrame(dlt, 0.3, &rng));
    dlts.push_back(CalibrateDlt(control.back()).dlt);
  }
  MeasureSynchronise(state, dlts, control, CamerasInMemory(cams));
}
BENCHMARK(BM_SynchroniseWithControlPoints)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The same pair given its calibrated DLTs alone (`sync --dlt`): Arg 0 as
// given; Arg 1 with --refine-calibration on, the given DLTs the prior
// (anchors in place of control points, the moving markers held out in
// blocks for the check; calibration_refinement.h).
void BM_SynchroniseFromGivenDlts(benchmark::State& state) {
  std::vector<Dlt> truth;
  const auto cams = TwoCameras(&truth);
  std::mt19937 rng(5);
  std::vector<Dlt> dlts;
  for (const Dlt& dlt : truth) dlts.push_back(CalibrateDlt(testing::ObservedControlFrame(dlt, 0.3, &rng)).dlt);
  MeasureSynchronise(state, dlts, {}, CamerasInMemory(cams));
}
BENCHMARK(BM_SynchroniseFromGivenDlts)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace dltsync

BENCHMARK_MAIN();
