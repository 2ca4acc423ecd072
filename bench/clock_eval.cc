// The clock of a long recording: the search alone (sync_windows windows of
// sync_span_s sampled from it) against the clock fitted to the windows that
// cover it (pipeline/synchronise.h, sync/drift.h FitClock). Analytic motion
// (tests/synthetic_motion.h): 2 gym cameras at 50 fps, the 15-point
// giant-circles body, 0.3 px noise, cam2's clock at several rates and a
// random offset. Prints per condition how often the answer was determined,
// the mean |error| of the offset (ms)
// and of the rate (ppm), how often the 95% intervals cover the truth, and
// the time each took. Run: build/bench/clock_eval [minutes] [seeds]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "dltsync/core/camera_source.h"
#include "pipeline/synchronise.h"
#include "synthetic_motion.h"

namespace {

using namespace dltsync;

struct Tally {
  double offset_error_s = 0.0, rate_error = 0.0, seconds = 0.0;
  int offset_covered = 0, rate_covered = 0, trials = 0, determined = 0;
  void Add(const SyncResult& r, double offset_s, double rate, double seconds_taken) {
    const CameraSync& c = r.cameras[1];
    ++trials;
    determined += r.determined;
    offset_error_s += std::abs(c.offset_s - offset_s);
    rate_error += std::abs(c.rate - rate);
    offset_covered += c.ci95_s[0] <= offset_s && offset_s <= c.ci95_s[1];
    rate_covered += c.rate_ci95[0] <= rate && rate <= c.rate_ci95[1];
    seconds += seconds_taken;
  }
  void Print(const char* label, double ppm, bool free_rate) const {
    std::printf("| %+.0f | %s | %s | %d/%d | %.4f | %s | %d/%d | ", ppm, free_rate ? "free" : "fixed", label,
                determined, trials, 1e3 * offset_error_s / trials,
                free_rate ? std::to_string(1e6 * rate_error / trials).c_str() : "-", offset_covered, trials);
    if (free_rate)
      std::printf("%d/%d | %.1f |\n", rate_covered, trials, seconds / trials);
    else
      std::printf("- | %.1f |\n", seconds / trials);
  }
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

int main(int argc, char** argv) {
  const double minutes = argc > 1 ? std::atof(argv[1]) : 5.0;
  const int seeds = argc > 2 ? std::atoi(argv[2]) : 3;
  const auto dlts = testing::GymCameras(2);
  const auto motion = [](int m, double t) { return testing::GiantCircleLandmark(m, t, false); };
  std::printf("%.1f-minute recordings, %d seeds per row\n\n", minutes, seeds);
  std::printf(
      "| cam2 clock (ppm) | rate | clock from | determined | mean offset error (ms) | mean rate error (ppm) | "
      "offset covered | rate covered | s per trial |\n|---|---|---|---|---|---|---|---|---|\n");
  std::vector<double> rates = {0.0, 50.0, -960.0};
  if (getenv("CLOCK_EVAL_PPM")) rates = {std::atof(getenv("CLOCK_EVAL_PPM"))};
  for (double ppm : rates)
    for (bool free_rate : {true, false}) {
      Tally search, windows;
      for (int s = 0; s < seeds; ++s) {
        std::mt19937 rng(7 + s);
        const double offset = std::uniform_real_distribution<double>(-0.3, 0.3)(rng), rate = 1.0 + 1e-6 * ppm;
        const std::uint32_t seed = 100 + 2 * s;
        const std::vector<CameraData> cams = {
            testing::SampleCamera("cam1", dlts[0], motion, {.duration_s = 60 * minutes, .noise_px = 0.3, .seed = seed}),
            testing::SampleCamera(
                "cam2", dlts[1], motion,
                {.duration_s = 60 * minutes, .offset_s = offset, .rate = rate, .noise_px = 0.3, .seed = seed + 1})};
        SyncOptions options;
        options.free_rate = free_rate;
        const CamerasInMemory source(cams);
        auto start = std::chrono::steady_clock::now();
        const SyncResult sampled = FindOffsets(source, dlts, options);
        search.Add(sampled, offset, rate, Seconds(start));
        if (getenv("CLOCK_EVAL_DEBUG"))
          std::fprintf(stderr, "search: offset %.6f rate %.7f note '%s' candidates %zu (truth %.6f)\n",
                       sampled.cameras[1].offset_s, sampled.cameras[1].rate, sampled.cameras[1].note.c_str(),
                       sampled.cameras[1].candidates.size(), offset);
        start = std::chrono::steady_clock::now();
        SyncResult covered;
        std::vector<Dlt> used;
        std::string error;
        if (!Synchronise(source, dlts, {}, options, &covered, &used, &error)) {
          std::fprintf(stderr, "%s\n", error.c_str());
          return 1;
        }
        windows.Add(covered, offset, rate, Seconds(start));
        std::fprintf(stderr, "%+.0f ppm %s seed %d: %d windows; %s\n", ppm, free_rate ? "free" : "fixed", s,
                     covered.cameras[1].clock_windows, (covered.cameras[1].note + "; " + covered.drift).c_str());
      }
      search.Print("the search", ppm, free_rate);
      windows.Print("covering windows", ppm, free_rate);
    }
  return 0;
}
