// DLT calibration of one camera from control points of known 3D position.
//
// The 11-parameter DLT solves, by linear least squares, the 2 equations per
// point
//   L1 x + L2 y + L3 z + L4 - u (L9 x + L10 y + L11 z) = u
//   L5 x + L6 y + L7 z + L8 - v (L9 x + L10 y + L11 z) = v
// (L12 = 1) in coordinates normalised for conditioning (Hartley 1997: centroid
// at the origin, mean distance sqrt(3) in 3D and sqrt(2) in the image), and
// maps the result back to L1..L11 in the caller's units. Abdel-Aziz & Karara
// (1971). Needs >= 6 points that are neither (nearly) coplanar nor collinear.
//
// The 12- and 16-parameter DLTs (distortion terms, dlt_types.h) start from
// that linear solution with no distortion (16: from the 12-parameter
// solution) and minimise the reprojection error in the observed image,
// sum |Project(x_i) - (u_i, v_i)|^2 to first order (calibrate.cc), over all
// 12 or 16 parameters by Levenberg-Marquardt (Ceres), in the same normalised
// coordinates. They need >= 7 and >= 9 points (more equations than unknowns).
// The errors reported are exact: Project inverts the correction.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "dltsync/core/dlt_types.h"

namespace dltsync {

struct ControlPointObservation {
  std::string name;
  Eigen::Vector3d point_in_world;  // object units
  Eigen::Vector2d uv_px;
};

struct CalibrateOptions {
  // Points whose spread across their thinnest direction is below this
  // fraction of the widest (ratio of singular values of the centred 3D
  // points) are "coplanar"; below it in the second direction, "collinear".
  // A 12 x 3 x 5 m frame of poles scores about 0.3; a wall of tags 0.001.
  double min_thickness_ratio = 0.01;
  // The model: 11 (no distortion), 12 (one radial term) or 16 (three radial
  // and two decentering terms).
  int parameters = 11;
  // A DLT of the same model to start the non-linear refinement from; by
  // default the linear 11-parameter solution with no distortion (and for 16
  // parameters, the 12-parameter solution from it).
  std::optional<Dlt> start;
};

struct DltCalibration {
  enum class Status { kOk, kTooFewPoints, kCollinear, kCoplanar, kDegenerate };
  Status status = Status::kTooFewPoints;
  std::string message;  // why, when status != kOk
  Dlt dlt;
  std::vector<double> reprojection_error_px;  // per point, |projected - observed|
  double rms_reprojection_px = 0.0;           // sqrt(mean(du^2 + dv^2))

  bool ok() const { return status == Status::kOk; }
};

DltCalibration CalibrateDlt(const std::vector<ControlPointObservation>& points, const CalibrateOptions& options = {});

const char* ToString(DltCalibration::Status status);

// Each of the 11-, 12- and 16-parameter DLTs fitted to the same points, with
// its reprojection RMS and its held-out error: the RMS over points of each
// point's reprojection error under the DLT calibrated without it. Up to
// kHeldOutFolds points that is leave-one-out; beyond, every point is held
// out once in kHeldOutFolds folds (point i in fold i mod kHeldOutFolds), so
// the cost stays at most 20 calibrations per model however large the
// object. A model that only fits noise lowers the first and not the second.
constexpr size_t kHeldOutFolds = 20;
struct DltModelAssessment {
  int parameters = 11;
  DltCalibration calibration;  // from all the points
  double rms_held_out_px = 0.0;
  int held_out_points = 0;  // points whose held-out calibration succeeded
};
std::vector<DltModelAssessment> AssessDltModels(const std::vector<ControlPointObservation>& points,
                                                const CalibrateOptions& options = {});
// The recommended model's parameter count: the fewest parameters unless more
// lower the held-out error by over kMinHeldOutGainFraction and 1/sqrt(n) of
// it, n the points held out, and by over kMinHeldOutGainPx (a gain below any
// detection's noise is a fit to nothing: noiseless points leave every
// model's held-out error at rounding level). The held-out RMS over n points
// is itself uncertain by about 1/sqrt(2n) of it: on a vault trial without
// distortion (19 points) the 16-parameter DLT's gain of 10.5% was chance,
// and through it the landmarks came out 79 mm off against 2 mm with 11
// parameters, the distortion terms extrapolated beyond the points. 0 when
// no model calibrated.
constexpr double kMinHeldOutGainFraction = 0.10;
constexpr double kMinHeldOutGainPx = 0.01;
int RecommendDltModel(const std::vector<DltModelAssessment>& models);

}  // namespace dltsync

namespace dltsync {

// The paper's "DLT error": each control point reconstructed from every camera
// that sees it (at least 2) with the calibrated DLTs, compared with its known
// position. observations[c] are camera c's observations, matched by name.
struct DltErrorReport {
  int points_used = 0;
  double rms_error = 0.0;                                       // object units
  std::vector<std::pair<std::string, double>> error_per_point;  // object units
};
DltErrorReport ComputeDltError(const std::vector<Dlt>& dlts,
                               const std::vector<std::vector<ControlPointObservation>>& observations);

}  // namespace dltsync
