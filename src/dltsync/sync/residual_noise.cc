#include "dltsync/sync/residual_noise.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>

namespace dltsync {

std::string UnexplainedResidualNote(double rms_distance, double noise_rms_distance) {
  if (!(noise_rms_distance > 0.0) || !(rms_distance > kUnexplainedResidualFactor * noise_rms_distance)) return "";
  char text[400];
  std::snprintf(text, sizeof text,
                "R is %.1f times what the detections' noise alone would leave (%.3g against %.3g object units): "
                "the model leaves out something the motion shows, such as a rolling shutter not given "
                "(--line-time, or free), lens distortion the DLT model lacks (--model auto), or cameras that do "
                "not see the same instants; the offsets may be biased beyond their intervals",
                rms_distance / noise_rms_distance, rms_distance, noise_rms_distance);
  return text;
}

double DetectionNoisePx(const SyncScene& scene, int cam) {
  double sum_sq = 0.0, dof = 0.0;
  for (int c = 0; c < static_cast<int>(scene.splines.size()); ++c) {
    if (cam >= 0 && c != cam) continue;
    for (const TrackSpline* spline : scene.splines[c]) {
      if (spline == nullptr) continue;
      for (const TrackSpline::Run& run : spline->runs())
        for (const QuinticSpline* s : {&run.u, &run.v}) {
          sum_sq += s->sample_count() * s->rms_residual() * s->rms_residual();
          dof += s->sample_count() - s->degrees_of_freedom();
        }
    }
  }
  return dof > 0.0 ? std::sqrt(sum_sq / dof) : 0.0;
}

namespace {

// One camera's part of a point: its planes, how their distances from x
// move with its image position (J), and its spline's smoothing (phi).
struct Seen {
  PlanePair planes;
  Eigen::Matrix2d jacobian;  // d(distances) / d(u, v), object units a pixel
  Eigen::Vector2d phi;       // df / n of the u and v splines' run
  double sigma_px = 0.0;
};

// Camera cam's part at camera time t, for the point x; false where its
// spline does not cover t.
bool SeenAt(const SyncScene& scene, int cam, int marker, double t, const Eigen::Vector3d& x, double sigma_px,
            Seen* out) {
  const TrackSpline* s = scene.splines[cam][marker];
  double u, v, weight;
  if (s == nullptr || !s->Evaluate(t, &u, &v, nullptr, nullptr, &weight)) return false;
  const TrackSpline::Run* run = s->RunAt(t);
  if (run == nullptr) return false;
  const Dlt& dlt = (*scene.dlts)[cam];
  const auto distances = [&](double du, double dv) {
    const PlanePair p = ObservationPlanes(dlt, u + du, v + dv, weight);
    return Eigen::Vector2d(p.normals * x - p.offsets);
  };
  constexpr double kStepPx = 0.01;
  out->planes = ObservationPlanes(dlt, u, v, weight);
  out->jacobian.col(0) = (distances(kStepPx, 0) - distances(-kStepPx, 0)) / (2 * kStepPx);
  out->jacobian.col(1) = (distances(0, kStepPx) - distances(0, -kStepPx)) / (2 * kStepPx);
  out->phi = {run->u.degrees_of_freedom() / std::max(1, run->u.sample_count()),
              run->v.degrees_of_freedom() / std::max(1, run->v.sample_count())};
  out->sigma_px = sigma_px;
  return true;
}

// E[r^2] of a point seen as `seen` (the header's formula); NaN where the
// planes do not determine a point.
double ExpectedR2(const std::vector<Seen>& seen) {
  const int rows = 2 * static_cast<int>(seen.size());
  Eigen::MatrixXd a(rows, 3);
  Eigen::VectorXd sqrt_w(rows);
  Eigen::MatrixXd sigma = Eigen::MatrixXd::Zero(rows, rows);
  double total = 0.0;
  for (size_t i = 0; i < seen.size(); ++i) {
    const Seen& s = seen[i];
    a.middleRows(2 * i, 2) = s.planes.normals;
    sqrt_w.segment(2 * i, 2).setConstant(std::sqrt(s.planes.weight));
    sigma.block(2 * i, 2 * i, 2, 2) =
        s.sigma_px * s.sigma_px * s.jacobian * s.phi.asDiagonal() * s.jacobian.transpose();
    total += s.planes.weight;
  }
  const Eigen::MatrixXd wa = sqrt_w.asDiagonal() * a;
  const Eigen::Matrix3d normal = wa.transpose() * wa;
  Eigen::LDLT<Eigen::Matrix3d> solve(normal);
  if (solve.info() != Eigen::Success || !solve.isPositive() || solve.vectorD().minCoeff() <= 0.0) return kNaN;
  const Eigen::MatrixXd hat = wa * solve.solve(wa.transpose());
  const Eigen::MatrixXd weighted_sigma = sqrt_w.asDiagonal() * sigma * sqrt_w.asDiagonal();
  const double expected = ((Eigen::MatrixXd::Identity(rows, rows) - hat) * weighted_sigma).trace();
  return expected / (2.0 * total);
}

}  // namespace

double NoiseRmsDistance(const SyncScene& scene, const std::vector<ClockMapping>& maps) {
  std::vector<double> sigma(scene.num_cameras);
  for (int c = 0; c < scene.num_cameras; ++c) sigma[c] = DetectionNoisePx(scene, c);
  double sum = 0.0, weight_sum = 0.0;
  std::vector<Seen> seen;
  std::vector<PlanePair> planes;
  for (const RefPoint& p : scene.points) {
    // The point where the planes meet, as GlobalR2Sum has it.
    PlanesAt(scene, p, maps, &planes);
    Eigen::Vector3d x;
    double sum_sq;
    if (planes.size() < 2 || !SolvePlanes(planes, &x, &sum_sq)) continue;
    seen.clear();
    Seen s;
    if (!SeenAt(scene, scene.ref, p.marker, p.t_ref, x, sigma[scene.ref], &s)) continue;
    seen.push_back(s);
    for (int c = 0; c < scene.num_cameras; ++c)
      if (c != scene.ref && SeenAt(scene, c, p.marker, maps[c].ToCamera(p.t_ref), x, sigma[c], &s)) seen.push_back(s);
    if (seen.size() < 2) continue;
    const double r2 = ExpectedR2(seen);
    if (std::isnan(r2)) continue;
    double weight = 0.0;
    for (const Seen& k : seen) weight += k.planes.weight;
    weight /= seen.size();
    sum += weight * r2;
    weight_sum += weight;
  }
  return weight_sum > 0.0 ? std::sqrt(sum / weight_sum) : kNaN;
}

}  // namespace dltsync
