// Offset accuracy of dltsync sync on analytic motion (tests/synthetic_motion.h):
// 2 cameras at 50 fps, 10 s of a 15-point giant-circle body, random offsets
// within +/-0.5 s, Gaussian pixel noise. Prints, per noise level, the mean and
// max absolute error over the trials and how often the 95% interval covered
// the truth. Run: build/bench/sync_accuracy [trials per noise level]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "dltsync/core/camera_source.h"
#include "dltsync/sync/offset_search.h"
#include "synthetic_motion.h"

int main(int argc, char** argv) {
  using namespace dltsync;
  const int trials = argc > 1 ? std::atoi(argv[1]) : 20;
  const auto dlts = testing::GymCameras(2);
  const auto motion = [](int m, double t) { return testing::GiantCircleLandmark(m, t, false); };
  std::printf(
      "| noise (px) | trials | mean abs error (ms) | max abs error (ms) | mean / frame | 95%% interval covers |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (double noise : {0.1, 0.3, 1.0, 3.0}) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> pick(-0.5, 0.5);
    double sum = 0.0, worst = 0.0;
    int covered = 0;
    for (int i = 0; i < trials; ++i) {
      const double offset = pick(rng);
      const std::uint32_t seed = 100 + 2 * i;
      std::vector<CameraData> cams = {
          testing::SampleCamera("cam1", dlts[0], motion, {.noise_px = noise, .seed = seed}),
          testing::SampleCamera("cam2", dlts[1], motion, {.offset_s = offset, .noise_px = noise, .seed = seed + 1})};
      const SyncResult r = FindOffsets(CamerasInMemory(cams), dlts, {});
      const double err = std::abs(r.cameras[1].offset_s - offset);
      sum += err;
      worst = std::max(worst, err);
      covered += r.cameras[1].ci95_s[0] <= offset && offset <= r.cameras[1].ci95_s[1];
    }
    std::printf("| %.1f | %d | %.4f | %.4f | 1/%.0f | %d/%d |\n", noise, trials, 1e3 * sum / trials, 1e3 * worst,
                0.02 / (sum / trials), covered, trials);
  }
  return 0;
}
