#include "dltsync/spline/track_spline.h"

#include <algorithm>

namespace dltsync {

TrackSpline TrackSpline::Fit(const Track& track, const TrackSplineOptions& options) {
  TrackSpline result;
  const int min_samples = std::max(options.min_run_samples, QuinticSpline::kMinSamples);
  const auto& s = track.samples;
  size_t begin = 0;
  while (begin < s.size()) {
    size_t end = begin + 1;
    while (end < s.size() && s[end].frame == s[end - 1].frame + 1) ++end;
    if (static_cast<int>(end - begin) >= min_samples) {
      std::vector<double> t, u, v, w;
      bool weighted = false;
      for (size_t i = begin; i < end; ++i) {
        t.push_back(s[i].time_s);
        u.push_back(s[i].u_px);
        v.push_back(s[i].v_px);
        w.push_back(s[i].weight);
        weighted |= s[i].weight != 1.0f;
      }
      if (!weighted) w.clear();
      auto fits = QuinticSpline::FitEach(t, {&u, &v}, options.spline, w);
      if (fits[0] && fits[1])
        result.runs_.push_back({std::move(*fits[0]), std::move(*fits[1]), weighted ? t : std::vector<double>{},
                                std::vector<float>(w.begin(), w.end())});
    }
    begin = end;
  }
  return result;
}

const TrackSpline::Run* TrackSpline::RunAt(double t) const {
  // The first run that ends at or after t; it contains t if it starts before it.
  auto it =
      std::lower_bound(runs_.begin(), runs_.end(), t, [](const Run& r, double time) { return r.u.t_end() < time; });
  return (it != runs_.end() && it->u.t_begin() <= t) ? &*it : nullptr;
}

double TrackSpline::Run::WeightAt(double t) const {
  if (weights.empty()) return 1.0;
  const size_t hi =
      std::clamp<size_t>(std::upper_bound(times_s.begin(), times_s.end(), t) - times_s.begin(), 1, times_s.size() - 1);
  const double a = (t - times_s[hi - 1]) / (times_s[hi] - times_s[hi - 1]);
  return (1.0 - a) * weights[hi - 1] + a * weights[hi];
}

bool TrackSpline::Evaluate(double t, double* u_px, double* v_px, double* du_px_per_s, double* dv_px_per_s,
                           double* weight) const {
  const Run* run = RunAt(t);
  if (run == nullptr) return false;
  double du, dv;
  run->u.EvaluateWithSlope(t, u_px, &du);
  run->v.EvaluateWithSlope(t, v_px, &dv);
  if (du_px_per_s) *du_px_per_s = du;
  if (dv_px_per_s) *dv_px_per_s = dv;
  if (weight) *weight = run->WeightAt(t);
  return true;
}

}  // namespace dltsync
