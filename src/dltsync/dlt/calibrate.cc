#include "dltsync/dlt/calibrate.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace dltsync {
namespace {

// One control point's reprojection residual in normalised coordinates, for
// the DLT with distortion: p[0..10] are L1..L11 of the normalised problem,
// d the kTerms distortion terms (1 or 5). The residual in the ideal image,
// (u + du) - u*, mapped back to the observed image by the inverse of the
// correction's Jacobian at the observed point, (I + J)^-1: the reprojection
// error to first order in its own size (sub-pixel), without inverting the
// correction, whose inverse (a Newton solve) can stall a solver near the
// image edges where the correction is barely invertible.
template <int kTerms>
struct ReprojectionCost {
  Eigen::Vector3d x;   // normalised world point
  Eigen::Vector2d uv;  // normalised observed image point
  template <typename T>
  bool operator()(const T* p, const T* d, T* residual) const {
    const T w = p[8] * x.x() + p[9] * x.y() + p[10] * x.z() + T(1.0);
    const T u_ideal = (p[0] * x.x() + p[1] * x.y() + p[2] * x.z() + p[3]) / w;
    const T v_ideal = (p[4] * x.x() + p[5] * x.y() + p[6] * x.z() + p[7]) / w;
    T all_terms[5] = {d[0], T(0.0), T(0.0), T(0.0), T(0.0)};
    if constexpr (kTerms == 5)
      for (int k = 1; k < 5; ++k) all_terms[k] = d[k];
    T du, dv, j[4];
    DltDistortionCorrection(p, all_terms, kTerms, T(uv.x()), T(uv.y()), &du, &dv, j);
    const T eu = T(uv.x()) + du - u_ideal, ev = T(uv.y()) + dv - v_ideal;
    const T a = T(1.0) + j[0], b = j[1], c = j[2], e = T(1.0) + j[3];
    const T det = a * e - b * c;
    residual[0] = (e * eu - b * ev) / det;
    residual[1] = (a * ev - c * eu) / det;
    return true;
  }
};

// Refines the normalised DLT l (11) and distortion terms d (terms) by
// Levenberg-Marquardt on the reprojection error. Returns false when the
// solver finds no usable solution (a run that stops at its iteration limit
// still counts: the errors reported for it are exact).
bool RefineWithDistortion(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector2d>& uv, int terms,
                          double* l, double* d) {
  ceres::Problem problem;
  for (size_t i = 0; i < x.size(); ++i) {
    ceres::CostFunction* cost = nullptr;
    if (terms == 1)
      cost = new ceres::AutoDiffCostFunction<ReprojectionCost<1>, 2, 11, 1>(new ReprojectionCost<1>{x[i], uv[i]});
    else
      cost = new ceres::AutoDiffCostFunction<ReprojectionCost<5>, 2, 11, 5>(new ReprojectionCost<5>{x[i], uv[i]});
    problem.AddResidualBlock(cost, nullptr, l, d);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  return summary.IsSolutionUsable() && std::isfinite(summary.final_cost);
}

}  // namespace

const char* ToString(DltCalibration::Status status) {
  switch (status) {
    case DltCalibration::Status::kOk:
      return "ok";
    case DltCalibration::Status::kTooFewPoints:
      return "too few points";
    case DltCalibration::Status::kCollinear:
      return "collinear points";
    case DltCalibration::Status::kCoplanar:
      return "coplanar points";
    case DltCalibration::Status::kDegenerate:
      return "degenerate configuration";
  }
  return "unknown";
}

namespace {

// Hartley's normalisation: object points centred and scaled to a mean
// distance of sqrt(3), image points to sqrt(2); X~ = T3 [X;1], u~ = T2 [u;1].
struct Normalisation {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector2d centroid_uv = Eigen::Vector2d::Zero();
  double s3 = 1.0, s2 = 1.0;
  Eigen::Matrix4d t3 = Eigen::Matrix4d::Identity();
  Eigen::Matrix3d t2 = Eigen::Matrix3d::Identity();
  Eigen::Vector3d X(const ControlPointObservation& p) const { return s3 * (p.point_in_world - centroid); }
  Eigen::Vector2d Uv(const ControlPointObservation& p) const { return s2 * (p.uv_px - centroid_uv); }
};

DltCalibration Failed(DltCalibration::Status status, const std::string& message) {
  DltCalibration result;
  result.status = status;
  result.message = message;
  return result;
}

// The points' normalisation, or the reason they cannot calibrate a DLT of
// `parameters` (too few, on a line, in a plane, one image position).
bool NormalisePoints(const std::vector<ControlPointObservation>& points, const CalibrateOptions& options,
                     Normalisation* norm, DltCalibration* failure) {
  const int n = static_cast<int>(points.size());
  const int parameters = options.parameters;
  if (parameters != 11 && parameters != 12 && parameters != 16) {
    *failure = Failed(DltCalibration::Status::kDegenerate,
                      "unknown DLT model " + std::to_string(parameters) + "; the models are 11, 12 and 16");
    return false;
  }
  const int min_points = parameters / 2 + 1;  // more equations than unknowns
  if (n < min_points) {
    *failure = Failed(DltCalibration::Status::kTooFewPoints,
                      "the " + std::to_string(parameters) + "-parameter DLT needs at least " +
                          std::to_string(min_points) + " control points, got " + std::to_string(n));
    return false;
  }
  for (const auto& p : points) norm->centroid += p.point_in_world, norm->centroid_uv += p.uv_px;
  norm->centroid /= n;
  norm->centroid_uv /= n;
  Eigen::MatrixXd centred(n, 3);
  double mean_dist = 0.0, mean_dist_uv = 0.0;
  for (int i = 0; i < n; ++i) {
    centred.row(i) = (points[i].point_in_world - norm->centroid).transpose();
    mean_dist += centred.row(i).norm();
    mean_dist_uv += (points[i].uv_px - norm->centroid_uv).norm();
  }
  mean_dist /= n;
  mean_dist_uv /= n;
  const Eigen::Vector3d spread = Eigen::JacobiSVD<Eigen::MatrixXd>(centred).singularValues();
  if (!(spread(0) > 0.0) || spread(1) < options.min_thickness_ratio * spread(0)) {
    *failure = Failed(DltCalibration::Status::kCollinear,
                      "the control points lie (nearly) on a line; the DLT needs a 3D object");
    return false;
  }
  if (spread(2) < options.min_thickness_ratio * spread(0)) {
    std::ostringstream os;
    os << "the control points lie (nearly) in a plane (thickness " << spread(2) / spread(0) << " of their extent, need "
       << options.min_thickness_ratio << "); the DLT needs points off the plane";
    *failure = Failed(DltCalibration::Status::kCoplanar, os.str());
    return false;
  }
  if (!(mean_dist_uv > 0.0)) {
    *failure = Failed(DltCalibration::Status::kDegenerate, "all control points have the same image position");
    return false;
  }
  norm->s3 = std::sqrt(3.0) / mean_dist;
  norm->s2 = std::sqrt(2.0) / mean_dist_uv;
  norm->t3.topLeftCorner<3, 3>() *= norm->s3;
  norm->t3.topRightCorner<3, 1>() = -norm->s3 * norm->centroid;
  norm->t2.topLeftCorner<2, 2>() *= norm->s2;
  norm->t2.topRightCorner<2, 1>() = -norm->s2 * norm->centroid_uv;
  return true;
}

// The 11 coefficients of the normalised points by linear least squares
// (the DLT's 2 equations a point, L12 = 1); false when they are not determined.
bool SolveLinearDlt(const std::vector<ControlPointObservation>& points, const Normalisation& norm, Eigen::VectorXd* l) {
  const int n = static_cast<int>(points.size());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * n, 11);
  Eigen::VectorXd b(2 * n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d x = norm.X(points[i]);
    const Eigen::Vector2d uv = norm.Uv(points[i]);
    a.row(2 * i) << x.x(), x.y(), x.z(), 1, 0, 0, 0, 0, -uv.x() * x.x(), -uv.x() * x.y(), -uv.x() * x.z();
    a.row(2 * i + 1) << 0, 0, 0, 0, x.x(), x.y(), x.z(), 1, -uv.y() * x.x(), -uv.y() * x.y(), -uv.y() * x.z();
    b(2 * i) = uv.x();
    b(2 * i + 1) = uv.y();
  }
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sv = svd.singularValues();
  if (!(sv(10) > 1e-10 * sv(0))) return false;
  *l = svd.solve(b);
  return true;
}

// The distortion terms (and the 11 refined with them) in normalised units,
// from options.start when it has as many terms, else from the linear
// solution (16 through 12: from the linear one the valley is long and flat,
// and the solver can stall in it). scale[k] turns term k into pixel units.
bool FitDistortion(const std::vector<ControlPointObservation>& points, const Normalisation& norm,
                   const CalibrateOptions& options, int terms, const double scale[5], Eigen::VectorXd* l,
                   double d_normalised[5]) {
  const int n = static_cast<int>(points.size());
  std::vector<Eigen::Vector3d> x(n);
  std::vector<Eigen::Vector2d> uv(n);
  for (int i = 0; i < n; ++i) x[i] = norm.X(points[i]), uv[i] = norm.Uv(points[i]);
  bool converged = true;
  if (options.start && options.start->distortion_terms == terms) {
    Eigen::Matrix<double, 3, 4> start = norm.t2 * options.start->Matrix() * norm.t3.inverse();
    start /= start(2, 3);
    for (int k = 0; k < 11; ++k) (*l)(k) = start(k / 4, k % 4);
    for (int k = 0; k < terms; ++k) d_normalised[k] = options.start->D[k] / scale[k];
  } else if (terms == 5) {
    converged = RefineWithDistortion(x, uv, 1, l->data(), d_normalised);
  }
  return converged && RefineWithDistortion(x, uv, terms, l->data(), d_normalised);
}

}  // namespace

DltCalibration CalibrateDlt(const std::vector<ControlPointObservation>& points, const CalibrateOptions& options) {
  DltCalibration result;
  Normalisation norm;
  if (!NormalisePoints(points, options, &norm, &result)) return result;
  const int parameters = options.parameters, terms = parameters - 11;
  Eigen::VectorXd l;
  if (!SolveLinearDlt(points, norm, &l))
    return Failed(DltCalibration::Status::kDegenerate, "the control points do not determine the 11 DLT coefficients");
  // Normalised image coordinates are s2 (u - centroid): a distortion term of
  // degree n in r scales by s2^n (the distortion centre maps with the
  // similarity, so it stays the principal point).
  const double s2 = norm.s2;
  const double scale[5] = {s2 * s2, std::pow(s2, 4), std::pow(s2, 6), s2, s2};
  double d_normalised[5] = {0, 0, 0, 0, 0};
  if (terms > 0 && !FitDistortion(points, norm, options, terms, scale, &l, d_normalised))
    return Failed(DltCalibration::Status::kDegenerate,
                  "the " + std::to_string(parameters) + "-parameter DLT found no usable solution");
  Eigen::Matrix<double, 3, 4> p_normalised;
  p_normalised << l(0), l(1), l(2), l(3), l(4), l(5), l(6), l(7), l(8), l(9), l(10), 1.0;
  Eigen::Matrix<double, 3, 4> p = norm.t2.inverse() * p_normalised * norm.t3;
  if (!(std::abs(p(2, 3)) > 1e-12 * p.norm()))
    return Failed(DltCalibration::Status::kDegenerate,
                  "the object origin lies on the camera's principal plane; move the origin");
  p /= p(2, 3);
  for (int k = 0; k < 11; ++k) result.dlt.L[k] = p(k / 4, k % 4);
  result.dlt.distortion_terms = terms;
  for (int k = 0; k < terms; ++k) result.dlt.D[k] = d_normalised[k] * scale[k];
  double sum_sq = 0.0;
  for (const auto& pt : points) {
    const double e = (result.dlt.Project(pt.point_in_world) - pt.uv_px).norm();
    result.reprojection_error_px.push_back(e);
    sum_sq += e * e;
  }
  result.rms_reprojection_px = std::sqrt(sum_sq / static_cast<double>(points.size()));
  result.status = DltCalibration::Status::kOk;
  return result;
}

}  // namespace dltsync

#include <map>

#include "dltsync/dlt/reconstruct.h"

namespace dltsync {

DltErrorReport ComputeDltError(const std::vector<Dlt>& dlts,
                               const std::vector<std::vector<ControlPointObservation>>& observations) {
  DltErrorReport report;
  std::map<std::string, std::pair<Eigen::Vector3d, std::vector<CameraObservation>>> by_name;
  for (size_t c = 0; c < observations.size() && c < dlts.size(); ++c)
    for (const auto& o : observations[c]) {
      auto& entry = by_name[o.name];
      entry.first = o.point_in_world;
      entry.second.push_back({&dlts[c], o.uv_px.x(), o.uv_px.y()});
    }
  double sum_sq = 0.0;
  for (const auto& [name, entry] : by_name) {
    if (entry.second.size() < 2) continue;
    const PointReconstruction r = ReconstructPoint(entry.second);
    if (!r.ok) continue;
    const double e = (r.point_in_world - entry.first).norm();
    report.error_per_point.emplace_back(name, e);
    sum_sq += e * e;
    ++report.points_used;
  }
  if (report.points_used > 0) report.rms_error = std::sqrt(sum_sq / report.points_used);
  return report;
}

}  // namespace dltsync

namespace dltsync {

std::vector<DltModelAssessment> AssessDltModels(const std::vector<ControlPointObservation>& points,
                                                const CalibrateOptions& options) {
  std::vector<DltModelAssessment> models;
  for (int parameters : {11, 12, 16}) {
    DltModelAssessment m;
    m.parameters = parameters;
    CalibrateOptions o = options;
    o.parameters = parameters;
    m.calibration = CalibrateDlt(points, o);
    if (m.calibration.ok()) {
      // Each held-out fit starts from the fit to all the points.
      o.start = m.calibration.dlt;
      double sum_sq = 0.0;
      const size_t folds = std::min(points.size(), kHeldOutFolds);
      for (size_t fold = 0; fold < folds; ++fold) {
        std::vector<ControlPointObservation> others;
        for (size_t i = 0; i < points.size(); ++i)
          if (i % folds != fold) others.push_back(points[i]);
        const DltCalibration held_out = CalibrateDlt(others, o);
        if (!held_out.ok()) continue;
        for (size_t i = fold; i < points.size(); i += folds) {
          sum_sq += (held_out.dlt.Project(points[i].point_in_world) - points[i].uv_px).squaredNorm();
          ++m.held_out_points;
        }
      }
      if (m.held_out_points > 0) m.rms_held_out_px = std::sqrt(sum_sq / m.held_out_points);
    }
    models.push_back(m);
  }
  return models;
}

int RecommendDltModel(const std::vector<DltModelAssessment>& models) {
  const DltModelAssessment* best = nullptr;
  for (const DltModelAssessment& m : models) {
    if (!m.calibration.ok() || m.held_out_points == 0) continue;
    if (best == nullptr) {
      best = &m;
      continue;
    }
    const double gain = std::max(kMinHeldOutGainFraction, 1.0 / std::sqrt(std::max(1, best->held_out_points)));
    if (m.rms_held_out_px < (1.0 - gain) * best->rms_held_out_px &&
        m.rms_held_out_px < best->rms_held_out_px - kMinHeldOutGainPx)
      best = &m;
  }
  return best ? best->parameters : 0;
}

}  // namespace dltsync
