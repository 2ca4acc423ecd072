// A marker track in one camera as continuous functions u(t), v(t).
//
// The track is split into runs of consecutive frame indices; each run with at
// least min_run_samples samples gets its own pair of QuinticSplines (one for
// u, one for v, each with its own smoothing). Between runs and outside them
// there is no value: a gap is never bridged and nothing is extrapolated.
// Samples are weighted in the fit by their weights (TrackSample::weight), and
// the weight at t is that of the samples either side, interpolated linearly.
#pragma once

#include <optional>
#include <vector>

#include "dltsync/core/digitised.h"
#include "dltsync/spline/quintic_spline.h"

namespace dltsync {

struct TrackSplineOptions {
  SplineOptions spline;
  // Runs shorter than this are left out (a quintic needs a few samples to be
  // more than a guess); at least QuinticSpline::kMinSamples.
  int min_run_samples = 6;
};

class TrackSpline {
 public:
  TrackSpline() = default;

 public:
  struct Run {
    QuinticSpline u;
    QuinticSpline v;
    // The samples' times and weights; empty when every weight is 1.
    std::vector<double> times_s;
    std::vector<float> weights;
    double WeightAt(double t) const;
  };

  static TrackSpline Fit(const Track& track, const TrackSplineOptions& options);

  // u, v (px), their rates (px/s) and the weight at t (s, the camera's
  // clock). Returns false when t is in no run.
  bool Evaluate(double t, double* u_px, double* v_px, double* du_px_per_s = nullptr, double* dv_px_per_s = nullptr,
                double* weight = nullptr) const;
  // The run containing t, or nullptr.
  const Run* RunAt(double t) const;

  const std::vector<Run>& runs() const { return runs_; }
  bool empty() const { return runs_.empty(); }

 private:
  std::vector<Run> runs_;  // in time order, disjoint
};

}  // namespace dltsync
