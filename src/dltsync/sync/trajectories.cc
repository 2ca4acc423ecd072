#include "dltsync/sync/trajectories.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "dltsync/core/parallel.h"
#include "dltsync/core/rolling_shutter.h"
#include "dltsync/dlt/reconstruct.h"
#include "dltsync/spline/quintic_spline.h"

namespace dltsync {

namespace {

// ReconstructTrajectories at the reference samples with stamp in [from_s,
// to_s): `stamped_reference` gives the stamps, `cameras` (at their
// observations' instants) the splines.
std::vector<TrajectorySample> Reconstruct(const CameraData& stamped_reference,
                                          const std::vector<const CameraData*>& cameras,
                                          const TrackSplineOptions& spline_options, const std::vector<Dlt>& dlts,
                                          const std::vector<ClockMapping>& mappings, double from_s, double to_s,
                                          TrackSplineCache* cache) {
  std::vector<TrajectorySample> out;
  // marker -> (camera, its track)
  std::map<std::string, std::vector<std::pair<int, const Track*>>> by_marker;
  for (size_t c = 0; c < cameras.size(); ++c)
    for (const Track& t : cameras[c]->tracks) by_marker[t.marker].emplace_back(static_cast<int>(c), &t);
  std::vector<CameraObservation> obs;
  for (const Track& track : stamped_reference.tracks) {
    const auto& tracks = by_marker[track.marker];
    if (tracks.size() < 2) continue;
    // This marker's splines only, fitted over the cores, let go before the
    // next marker: memory holds one marker's splines, not every track's.
    std::vector<TrackSpline> splines(tracks.size());
    ParallelFor(tracks.size(), [&](size_t i, unsigned) {
      splines[i] = cache ? cache->FitOrFind(tracks[i].first, *tracks[i].second, false)
                         : TrackSpline::Fit(*tracks[i].second, spline_options);
    });
    for (const TrackSample& s : track.samples) {
      if (s.time_s < from_s || s.time_s >= to_s) continue;
      obs.clear();
      for (size_t i = 0; i < tracks.size(); ++i) {
        const int c = tracks[i].first;
        const double t = (s.time_s - mappings[c].offset_s) / mappings[c].rate;
        double u, v, weight;
        if (splines[i].Evaluate(t, &u, &v, nullptr, nullptr, &weight)) obs.push_back({&dlts[c], u, v, weight});
      }
      if (obs.size() < 2) continue;
      const PointReconstruction r = ReconstructPoint(obs);
      if (!r.ok) continue;
      out.push_back({s.time_s, track.marker, r.point_in_world, r.rms_distance, static_cast<int>(obs.size())});
    }
  }
  std::sort(out.begin(), out.end(), [](const TrajectorySample& a, const TrajectorySample& b) {
    return a.time_s != b.time_s ? a.time_s < b.time_s : a.marker < b.marker;
  });
  return out;
}

constexpr double kInf = std::numeric_limits<double>::infinity();
// Samples read beyond each end of a window, so that the splines there are
// those of the whole tracks, s.
constexpr double kSplineContextS = 1.0;

}  // namespace

bool ReconstructTrajectories(const CameraSource& cameras, const TrackSplineOptions& spline_options,
                             const std::vector<Dlt>& dlts, const std::vector<ClockMapping>& mappings, int reference,
                             double window_s, const TrajectorySink& sink, std::string* error, TrackSplineCache* cache) {
  const CameraData& ref = cameras.Extent(reference);
  const double length = ref.last_time_s - ref.first_time_s;
  const int windows = length <= window_s ? 1 : static_cast<int>(std::ceil(length / window_s));
  for (int w = 0; w < windows; ++w) {
    const double from = windows == 1 ? -kInf : ref.first_time_s + w * window_s;
    const double to = w + 1 == windows ? kInf : ref.first_time_s + (w + 1) * window_s;
    std::vector<std::shared_ptr<const CameraData>> loaded(cameras.size());
    std::vector<CameraData> instants(cameras.size());  // of rolling-shutter cameras
    std::vector<const CameraData*> pointers;
    for (size_t c = 0; c < cameras.size(); ++c) {
      const ClockMapping& m = mappings[c];
      const double begin = (std::max(from, ref.first_time_s) - m.offset_s) / m.rate - kSplineContextS;
      const double end = (std::min(to, ref.last_time_s) - m.offset_s) / m.rate + kSplineContextS;
      const bool whole = windows == 1;
      if (!(whole ? cameras.LoadWhole(c, &loaded[c], error)
                  : cameras.Load(c, {{begin, end}}, nullptr, &loaded[c], error)))
        return false;
      if (m.line_time_s != 0.0 && !ToInstants(*loaded[c], m.line_time_s, nullptr, &instants[c], error)) return false;
      pointers.push_back(m.line_time_s != 0.0 ? &instants[c] : loaded[c].get());
    }
    if (!sink(Reconstruct(*loaded[reference], pointers, spline_options, dlts, mappings, from, to, cache), error))
      return false;
  }
  return true;
}

std::vector<TrajectorySample> FillAndSmooth(const std::vector<TrajectorySample>& samples,
                                            const std::vector<double>& frame_times_s, int max_gap_frames, bool smooth) {
  std::map<std::string, std::vector<const TrajectorySample*>> by_marker;
  for (const auto& s : samples) by_marker[s.marker].push_back(&s);
  const auto frame_of = [&](double t) {
    return static_cast<int>(std::lower_bound(frame_times_s.begin(), frame_times_s.end(), t - 1e-9) -
                            frame_times_s.begin());
  };
  SplineOptions options;
  if (!smooth) {
    options.mode = SplineOptions::Mode::kFixedLambda;
    options.lambda = 0.0;
  }
  std::vector<TrajectorySample> out;
  for (auto& [marker, list] : by_marker) {
    std::sort(list.begin(), list.end(), [](auto* a, auto* b) { return a->time_s < b->time_s; });
    size_t begin = 0;
    while (begin < list.size()) {
      // A run: consecutive samples at most max_gap_frames frames apart.
      size_t end = begin + 1;
      while (end < list.size() && frame_of(list[end]->time_s) - frame_of(list[end - 1]->time_s) <= max_gap_frames + 1)
        ++end;
      std::vector<double> t, x[3];
      for (size_t i = begin; i < end; ++i) {
        t.push_back(list[i]->time_s);
        for (int k = 0; k < 3; ++k) x[k].push_back(list[i]->point_in_world(k));
      }
      std::optional<QuinticSpline> fit[3];
      bool ok = t.size() >= 6;
      for (int k = 0; ok && k < 3; ++k) ok = (fit[k] = QuinticSpline::Fit(t, x[k], options)).has_value();
      if (!ok) {
        for (size_t i = begin; i < end; ++i) out.push_back(*list[i]);
        begin = end;
        continue;
      }
      size_t next = begin;
      for (int f = frame_of(t.front()); f <= frame_of(t.back()) && f < static_cast<int>(frame_times_s.size()); ++f) {
        const double time = frame_times_s[f];
        TrajectorySample s;
        if (next < end && std::abs(list[next]->time_s - time) < 1e-9) {
          s = *list[next++];
        } else {
          s.time_s = time;
          s.marker = marker;
          s.filled = true;
          s.rms_distance = std::numeric_limits<double>::quiet_NaN();
        }
        if (s.filled || smooth)
          for (int k = 0; k < 3; ++k) s.point_in_world(k) = fit[k]->Evaluate(time);
        out.push_back(s);
      }
      begin = end;
    }
  }
  std::sort(out.begin(), out.end(), [](const TrajectorySample& a, const TrajectorySample& b) {
    return a.time_s != b.time_s ? a.time_s < b.time_s : a.marker < b.marker;
  });
  return out;
}

}  // namespace dltsync
