#include "dltsync/sync/objective.h"

#include <algorithm>
#include <cmath>

namespace dltsync {

double PointR2(std::span<const PlanePair> planes, double* weight) {
  Eigen::Vector3d x;
  double sum_sq;
  if (!SolvePlanes(planes, &x, &sum_sq)) return kNaN;
  double total = 0.0;
  for (const PlanePair& p : planes) total += p.weight;
  if (weight) *weight = total / planes.size();
  return sum_sq / (2.0 * total);
}

bool PairedPointR2(const SyncScene& scene, const RefPoint& p, int cam, double t_cam, double* r2, double* weight) {
  PlanePair planes[2];
  planes[0] = p.ref_planes;
  if (!scene.Planes(cam, p.marker, t_cam, &planes[1])) return false;
  *r2 = PointR2(planes, weight);
  return !std::isnan(*r2);
}

double PairR2(const SyncScene& scene, const std::vector<int>& point_ids, int cam, const ClockMapping& map, int* count) {
  double sum = 0.0, weight_sum = 0.0;
  int n = 0;
  for (int id : point_ids) {
    const RefPoint& p = scene.points[id];
    double r2, weight;
    if (!PairedPointR2(scene, p, cam, map.ToCamera(p.t_ref), &r2, &weight)) continue;
    sum += weight * r2;
    weight_sum += weight;
    ++n;
  }
  *count = n;
  return n > 0 ? sum / weight_sum : kNaN;
}

void PlanesAt(const SyncScene& scene, const RefPoint& p, const std::vector<ClockMapping>& maps,
              std::vector<PlanePair>* planes) {
  planes->assign(1, p.ref_planes);
  for (int c = 0; c < scene.num_cameras; ++c) {
    PlanePair pp;
    if (c != scene.ref && scene.Planes(c, p.marker, maps[c].ToCamera(p.t_ref), &pp)) planes->push_back(pp);
  }
}

// R^2 summed over the reference points with every camera at its mapping
// (points that no other camera covers are skipped); *count: points used.
double GlobalR2Sum(const SyncScene& scene, const std::vector<ClockMapping>& maps, int* count, double* weight_sum) {
  double sum = 0.0;
  *count = 0;
  *weight_sum = 0.0;
  std::vector<PlanePair> planes;
  for (const RefPoint& p : scene.points) {
    PlanesAt(scene, p, maps, &planes);
    if (planes.size() < 2) continue;
    double weight;
    const double r2 = PointR2(planes, &weight);
    if (!std::isnan(r2)) sum += weight * r2, *weight_sum += weight, ++*count;
  }
  return sum;
}

bool CoverPoint(const SyncScene& scene, const RefPoint& p, const std::vector<ClockMapping>& maps, CoveringRuns* others,
                Eigen::Vector3d* start) {
  std::vector<PlanePair> planes(1, p.ref_planes);
  others->clear();
  for (int c = 0; c < scene.num_cameras; ++c) {
    if (c == scene.ref || scene.splines[c][p.marker] == nullptr) continue;
    const double t = maps[c].ToCamera(p.t_ref), margin = scene.frame_period_s[c];
    const TrackSpline::Run* run = scene.RunCovering(c, p.marker, t - margin, t + margin);
    PlanePair pp;
    if (run == nullptr || !scene.Planes(c, p.marker, t, &pp)) continue;
    planes.push_back(pp);
    others->emplace_back(c, run);
  }
  double sum_sq;
  return !others->empty() && SolvePlanes(planes, start, &sum_sq);
}

void Attach(SyncScene* scene, int cam, std::shared_ptr<const FittedCamera> fit) {
  std::fill(scene->splines[cam].begin(), scene->splines[cam].end(), nullptr);
  for (size_t k = 0; k < fit->markers.size(); ++k) {
    const auto m = scene->marker_index.find(fit->markers[k]);
    if (m != scene->marker_index.end() && !fit->splines[k].empty()) scene->splines[cam][m->second] = &fit->splines[k];
  }
  scene->attached[cam] = std::move(fit);
}

int BuildScene(const CameraSource& source, const CameraData& ref_data,
               const std::vector<std::shared_ptr<const FittedCamera>>& fitted, const std::vector<Dlt>& dlts,
               int reference, const std::set<std::string>& moving, SyncScene* scene) {
  const int nc = static_cast<int>(source.size());
  const int ref = reference;
  scene->dlts = &dlts;
  scene->ref = ref;
  scene->num_cameras = nc;
  for (const Track& t : ref_data.tracks) {
    scene->marker_index.emplace(t.marker, static_cast<int>(scene->markers.size()));
    scene->markers.push_back(t.marker);
  }
  scene->splines.assign(nc, std::vector<const TrackSpline*>(scene->markers.size(), nullptr));
  scene->attached.assign(nc, nullptr);
  for (int c = 0; c < nc; ++c) {
    scene->frame_period_s.push_back(source.Extent(c).frame_period_s);
    Attach(scene, c, fitted[c]);
  }
  // Markers that stand still in every camera (a calibration object) say
  // nothing about time and would only dilute R: they are left out (and have
  // no splines).
  int static_markers = 0;
  // Reference points: every sample of a moving reference marker that some
  // other camera also tracks, at the reference's own observation instant.
  // (Room for them at once: hundreds of kB, grown step by step, would be
  // mapped and copied afresh at each step.)
  size_t moving_samples = 0;
  for (const Track& t : ref_data.tracks) moving_samples += moving.count(t.marker) ? t.samples.size() : 0;
  scene->points.reserve(scene->points.size() + moving_samples);
  for (const Track& t : ref_data.tracks) {
    const int m = scene->marker_index[t.marker];
    if (!moving.count(t.marker)) {
      bool seen_elsewhere = false;
      for (int c = 0; c < nc; ++c) seen_elsewhere |= (c != ref && source.Extent(c).Find(t.marker) != nullptr);
      static_markers += seen_elsewhere;
      continue;
    }
    bool shared = false;
    for (int c = 0; c < nc; ++c) shared |= (c != ref && scene->splines[c][m] != nullptr);
    if (!shared || scene->splines[ref][m] == nullptr) continue;
    for (const TrackSample& s : t.samples) {
      double u, v, weight;
      if (!scene->splines[ref][m]->Evaluate(s.time_s, &u, &v, nullptr, nullptr, &weight)) continue;
      scene->points.push_back({m, s.time_s, ObservationPlanes(dlts[ref], u, v, weight), s.frame});
    }
  }
  std::sort(scene->points.begin(), scene->points.end(),
            [](const RefPoint& a, const RefPoint& b) { return a.t_ref < b.t_ref; });
  return static_markers;
}

double ImageMotionPx(const Track& track) {
  if (track.samples.size() < 2) return 0.0;
  std::vector<double> u, v;
  for (const TrackSample& s : track.samples) u.push_back(s.u_px), v.push_back(s.v_px);
  const auto range = [](std::vector<double>& x) {
    std::sort(x.begin(), x.end());
    const size_t lo = x.size() / 20, hi = x.size() - 1 - x.size() / 20;
    return x[hi] - x[lo];
  };
  return std::max(range(u), range(v));
}

std::set<std::string> MovingMarkersOf(const std::vector<const CameraData*>& cameras, double min_motion_px) {
  std::set<std::string> moving;
  for (const CameraData* cam : cameras)
    for (const Track& t : cam->tracks)
      if (ImageMotionPx(t) >= min_motion_px) moving.insert(t.marker);
  return moving;
}

RowsSeen RowsSeenBy(const SyncScene& scene, int cam) {
  std::vector<double> rows;
  for (const TrackSpline* s : scene.splines[cam])
    if (s != nullptr)
      for (const TrackSpline::Run& run : s->runs())
        for (int i = 0; i <= 8; ++i)
          rows.push_back(run.v.Evaluate(run.v.t_begin() + i * (run.v.t_end() - run.v.t_begin()) / 8));
  const double lowest_any = scene.lowest_row_px.empty() ? 0.0 : scene.lowest_row_px[cam];
  if (rows.size() < 2) return {0.0, lowest_any};
  std::sort(rows.begin(), rows.end());
  return {rows[rows.size() * 95 / 100] - rows[rows.size() * 5 / 100], std::max(rows.back(), lowest_any)};
}

double LongestLineTime(const SyncScene& scene, int cam) {
  return scene.frame_period_s[cam] / std::max(RowsSeenBy(scene, cam).lowest_px + 1.0, 1.0);
}

}  // namespace dltsync
