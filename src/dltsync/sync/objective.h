// The offset search's objective (Yeadon & King, eqs. 4 and 5), as the
// stages of FindOffsets share it: the reference points (every moving marker
// at every reference frame, with its two normalised DLT planes), every
// camera's splines of its moving markers, and R^2 of a point, of a pair of
// cameras, and of all cameras at given clock mappings.
//   r^2 (one point)  = (sum of squared plane distances) / (2 * cameras)
//   R^2 (all points) = mean of r^2 over the points that another camera covers
// With weighted observations (DigitisedRow::weight w_i, a keypoint's
// likelihood; dlt/reconstruct.h), each point's planes are weighted and the
// point counts by W = mean of its w_i:
//   r^2 = sum_i w_i |d_i|^2 / (2 sum_i w_i),   R^2 = sum_p W_p r_p^2 / sum_p W_p,
// so that R^2 is proportional to sum_p sum_i w_i |d_i|^2 / n_p, the weighted
// least-squares objective; with every w_i = 1 it is the method's R^2.
// Units: seconds, pixels, object units.
#pragma once

#include <limits>
#include <memory>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "dltsync/core/camera_source.h"
#include "dltsync/core/digitised.h"
#include "dltsync/core/dlt_types.h"
#include "dltsync/core/sync_types.h"
#include "dltsync/dlt/reconstruct.h"
#include "dltsync/spline/track_spline.h"

namespace dltsync {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One marker at one reference frame: the unit of the objective.
struct RefPoint {
  int marker = 0;
  double t_ref = 0.0;    // the reference's observation instant (its sample's)
  PlanePair ref_planes;  // from the reference camera's spline at t_ref
  int frame = 0;         // the reference frame it was seen in
};

// One camera's moving-marker splines, as fitted from the part of its
// recording that a stage read.
struct FittedCamera {
  std::vector<std::string> markers;  // per track
  std::vector<TrackSpline> splines;  // per track; empty for markers that stand still
};

// The objective's data. splines[c][m] is null where camera c has no
// spline of marker m (it stands still, or the part read does not hold it).
struct SyncScene {
  const std::vector<Dlt>* dlts = nullptr;
  int ref = 0;
  int num_cameras = 0;
  // The line times at whose instants the splines were fitted, per camera
  // (core/rolling_shutter.h); empty for none.
  std::vector<double> line_time_s;
  double LineTime(int c) const { return line_time_s.empty() ? 0.0 : line_time_s[c]; }
  // The lowest row (largest v) of any marker, moving or not, in the parts
  // read to build the scene, per camera, px; empty when not known.
  std::vector<double> lowest_row_px;
  std::vector<std::string> markers;
  std::map<std::string, int> marker_index;
  std::vector<std::vector<const TrackSpline*>> splines;       // [camera][marker], may be null
  std::vector<std::shared_ptr<const FittedCamera>> attached;  // [camera]: what splines points into
  std::vector<RefPoint> points;                               // in time order
  std::vector<double> frame_period_s;

  bool Planes(int cam, int marker, double t_cam, PlanePair* out) const {
    const TrackSpline* s = splines[cam][marker];
    double u, v, weight;
    if (s == nullptr || !s->Evaluate(t_cam, &u, &v, nullptr, nullptr, &weight)) return false;
    *out = ObservationPlanes((*dlts)[cam], u, v, weight);
    return true;
  }
  // The run of camera cam's spline covering the whole interval, or nullptr.
  const TrackSpline::Run* RunCovering(int cam, int marker, double t0, double t1) const {
    const TrackSpline* s = splines[cam][marker];
    if (s == nullptr) return nullptr;
    const TrackSpline::Run* a = s->RunAt(std::min(t0, t1));
    return (a != nullptr && a == s->RunAt(std::max(t0, t1))) ? a : nullptr;
  }
};

// The other cameras that cover reference point p at the mappings, each with
// the run of its spline that holds a frame of margin either side (so that a
// solver's steps stay inside it), and the point where all the planes meet:
// what the joint stages start each point from. False when no other camera
// covers p or the planes do not determine a point.
using CoveringRuns = std::vector<std::pair<int, const TrackSpline::Run*>>;
bool CoverPoint(const SyncScene& scene, const RefPoint& p, const std::vector<ClockMapping>& maps, CoveringRuns* others,
                Eigen::Vector3d* start);

// r^2 of one point from its planes (2 per camera); NaN when they do not
// determine a point. *weight (if given): the point's weight W in R^2.
double PointR2(std::span<const PlanePair> planes, double* weight = nullptr);

// Reference point p paired with camera `cam` at camera time t_cam: its r^2
// and weight W (PointR2). False where the camera's spline has no plane
// there or the planes do not determine a point. The one evaluation the
// coarse scan, the fine look and PairR2 sum.
bool PairedPointR2(const SyncScene& scene, const RefPoint& p, int cam, double t_cam, double* r2, double* weight);

// R^2 of the reference paired with camera `cam` alone at its mapping map,
// over the points where camera `cam` has data. *count: points used.
double PairR2(const SyncScene& scene, const std::vector<int>& point_ids, int cam, const ClockMapping& map, int* count);

// Reference point p's planes: the reference's, then every other camera's
// that its spline has at its mapping (maps[c]) of p's instant.
void PlanesAt(const SyncScene& scene, const RefPoint& p, const std::vector<ClockMapping>& maps,
              std::vector<PlanePair>* planes);

// sum_p W_p r_p^2 over the reference points with every camera at its mapping
// (points that no other camera covers are skipped); *count: points used,
// *weight_sum: their sum_p W_p (R^2 is the ratio).
double GlobalR2Sum(const SyncScene& scene, const std::vector<ClockMapping>& maps, int* count, double* weight_sum);

// The rows camera cam's markers are seen at in the scene: the 5-95% span of
// the moving ones (their splines, sampled) and the lowest of any (largest
// v, lowest_row_px included), px.
struct RowsSeen {
  double span_px = 0.0;
  double lowest_px = 0.0;
};
RowsSeen RowsSeenBy(const SyncScene& scene, int cam);
// The longest line time camera cam can have, s a row: a readout of one
// frame period down to the lowest row any of its markers is seen at.
double LongestLineTime(const SyncScene& scene, int cam);
// The joint refinement keeps a free line time within this part of the
// longest (an instant must stay inside its frame whatever the motion tells).
constexpr double kLineTimeLimitFraction = 0.95;

// Camera cam's splines in the objective are those of `fit` from now on.
void Attach(SyncScene* scene, int cam, std::shared_ptr<const FittedCamera> fit);

// The objective's data: a marker numbering (the reference's markers, by
// name), every camera's splines as first fitted (`fitted`, the reference's
// from ref_data) and the reference points. Returns the number of markers
// left out because they stand still.
int BuildScene(const CameraSource& source, const CameraData& ref_data,
               const std::vector<std::shared_ptr<const FittedCamera>>& fitted, const std::vector<Dlt>& dlts,
               int reference, const std::set<std::string>& moving, SyncScene* scene);

// How far a marker travels in the image: the larger of the 5-95% ranges of
// its u and v, px. Robust to a few outlying detections.
double ImageMotionPx(const Track& track);
// The markers that move by at least min_motion_px in some camera.
std::set<std::string> MovingMarkersOf(const std::vector<const CameraData*>& cameras, double min_motion_px);

}  // namespace dltsync
