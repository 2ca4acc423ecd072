#include "dltsync/sync/calibration_interval.h"

#include <cmath>
#include <limits>
#include <random>

#include "dltsync/sync/slice.h"

namespace dltsync {

double ControlPointNoisePx(const Dlt& dlt, const std::vector<ControlPointObservation>& points) {
  const int dof = 2 * static_cast<int>(points.size()) - dlt.parameter_count();
  if (dof <= 0) return 0.0;
  double sum_sq = 0.0;
  for (const ControlPointObservation& o : points) sum_sq += (dlt.Project(o.point_in_world) - o.uv_px).squaredNorm();
  return std::sqrt(sum_sq / dof);
}

namespace {

// The scene's reference points with the reference's planes from `dlts`.
SyncScene WithDlts(const SyncScene& scene, const std::vector<Dlt>& dlts) {
  SyncScene out = scene;
  out.dlts = &dlts;
  for (RefPoint& p : out.points) {
    double u, v, weight;
    if (scene.splines[scene.ref][p.marker]->Evaluate(p.t_ref, &u, &v, nullptr, nullptr, &weight))
      p.ref_planes = ObservationPlanes(dlts[scene.ref], u, v, weight);
  }
  return out;
}

// One replicate's DLTs: every camera recalibrated from its displaced points.
bool DisplacedCalibration(const std::vector<Dlt>& dlts,
                          const std::vector<std::vector<ControlPointObservation>>& control,
                          const std::vector<double>& noise_px, std::mt19937* rng, std::vector<Dlt>* out) {
  *out = dlts;
  for (size_t c = 0; c < dlts.size(); ++c) {
    std::normal_distribution<double> noise(0.0, noise_px[c]);
    std::vector<ControlPointObservation> displaced = control[c];
    for (ControlPointObservation& o : displaced) o.uv_px += Eigen::Vector2d(noise(*rng), noise(*rng));
    CalibrateOptions options;
    options.parameters = dlts[c].parameter_count();
    if (options.parameters > 11) options.start = dlts[c];
    const DltCalibration k = CalibrateDlt(displaced, options);
    if (!k.ok()) return false;
    (*out)[c] = k.dlt;
  }
  return true;
}

}  // namespace

std::vector<double> CalibrationOffsetSigma(const SyncScene& scene,
                                           const std::vector<std::vector<ControlPointObservation>>& control,
                                           const std::vector<ClockMapping>& maps, const SyncOptions& options) {
  const int nc = scene.num_cameras;
  const std::vector<Dlt>& dlts = *scene.dlts;
  std::vector<double> noise_px(nc);
  for (int c = 0; c < nc; ++c) noise_px[c] = ControlPointNoisePx(dlts[c], control[c]);
  std::vector<int> all_ids(scene.points.size()), all_cams(nc);
  for (size_t i = 0; i < all_ids.size(); ++i) all_ids[i] = static_cast<int>(i);
  for (int c = 0; c < nc; ++c) all_cams[c] = c;
  std::vector<double> sum(nc, 0.0), sum_sq(nc, 0.0);
  std::vector<int> count(nc, 0);
  std::mt19937 rng(options.seed);
  for (int b = 0; b < kCalibrationReplicates; ++b) {
    std::vector<Dlt> replicate;
    if (!DisplacedCalibration(dlts, control, noise_px, &rng, &replicate)) continue;
    const SyncScene displaced = WithDlts(scene, replicate);
    for (int c = 0; c < nc; ++c) {
      if (c == scene.ref) continue;
      const Slice slice = FitSlice(displaced, maps, all_cams, c, maps[c].offset_s, options, all_ids);
      if (!slice.note.empty()) continue;
      const double d = slice.fit.t0_s - maps[c].offset_s;
      sum[c] += d;
      sum_sq[c] += d * d;
      ++count[c];
    }
  }
  std::vector<double> sigma(nc, 0.0);
  for (int c = 0; c < nc; ++c) {
    if (c == scene.ref) continue;
    if (2 * count[c] < kCalibrationReplicates) {
      sigma[c] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const double mean = sum[c] / count[c];
    sigma[c] = std::sqrt(std::max(0.0, (sum_sq[c] - count[c] * mean * mean) / (count[c] - 1)));
  }
  return sigma;
}

void WidenIntervals(const std::vector<double>& calibration_sigma_s, SyncResult* result) {
  for (size_t c = 0; c < result->cameras.size() && c < calibration_sigma_s.size(); ++c) {
    CameraSync& cs = result->cameras[c];
    if (cs.is_reference) continue;
    const double extra = 1.96 * calibration_sigma_s[c];
    const double low = cs.offset_s - cs.ci95_s[0], high = cs.ci95_s[1] - cs.offset_s;
    cs.ci95_s[0] = cs.offset_s - std::hypot(low, extra);
    cs.ci95_s[1] = cs.offset_s + std::hypot(high, extra);
  }
}

}  // namespace dltsync
