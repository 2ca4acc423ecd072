#include "dltsync/sync/offset_search.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <sstream>

#include "dltsync/core/parallel.h"
#include "dltsync/core/rolling_shutter.h"
#include "dltsync/sync/bootstrap.h"
#include "dltsync/sync/calibration_interval.h"
#include "dltsync/sync/camera_loader.h"
#include "dltsync/sync/coarse_scan.h"
#include "dltsync/sync/genlock.h"
#include "dltsync/sync/joint_refinement.h"
#include "dltsync/sync/objective.h"
#include "dltsync/sync/residual_noise.h"
#include "dltsync/sync/slice.h"

namespace dltsync {

bool SyncOptions::IsValid(std::string* error) const {
  std::ostringstream os;
  if (!(max_offset_s > 0.0))
    os << "max_offset_s must be > 0";
  else if (!(min_overlap_fraction > 0.0 && min_overlap_fraction <= 1.0))
    os << "min_overlap_fraction must be in (0, 1]";
  else if (!(tolerance_s >= 0.0 && std::isfinite(tolerance_s)))
    os << "tolerance_s must be a finite number >= 0";
  else if (!(ambiguity_ratio >= 1.0))
    os << "ambiguity_ratio must be >= 1";
  else if (bootstrap_replicates < 0)
    os << "bootstrap_replicates must be >= 0";
  else if (!(sync_span_s > 0.0) || sync_windows < 1)
    os << "sync_span_s must be > 0 and sync_windows >= 1";
  else if (!(survey_sigma > 0.0 && std::isfinite(survey_sigma)))
    os << "survey_sigma must be a finite number > 0";
  else if (!(dlt_prior_px > 0.0 && std::isfinite(dlt_prior_px)))
    os << "dlt_prior_px must be a finite number > 0";
  else if (coarse_max_frames < 3)
    os << "coarse_max_frames must be >= 3";
  else if (max_window_frames < 1)
    os << "max_window_frames must be >= 1";
  else if (std::any_of(line_time_s.begin(), line_time_s.end(),
                       [](double l) { return !std::isnan(l) && !(std::abs(l) < 1e-3); }))
    os << "line_time_s must be seconds a row, |l| < 0.001 (a readout of the rows, not of the frame), or NaN (free)";
  else if (!splines.spline.IsValid(error))
    return false;
  if (os.str().empty()) return true;
  *error = os.str();
  return false;
}

bool SyncOptions::AnyLineTimeFree() const {
  return std::any_of(line_time_s.begin(), line_time_s.end(), [](double l) { return std::isnan(l); });
}

std::vector<TrackSpline> FitTrackSplines(const CameraData& camera, const TrackSplineOptions& options,
                                         const std::set<std::string>* only, TrackSplineCache* cache, int camera_index,
                                         bool keep) {
  std::vector<TrackSpline> splines(camera.tracks.size());
  std::vector<size_t> jobs;
  for (size_t k = 0; k < camera.tracks.size(); ++k)
    if (!only || only->count(camera.tracks[k].marker)) jobs.push_back(k);
  // Tracks are independent: share them out over the cores.
  ParallelFor(jobs.size(), [&](size_t j, unsigned) {
    splines[jobs[j]] = cache ? cache->FitOrFind(camera_index, camera.tracks[jobs[j]], keep)
                             : TrackSpline::Fit(camera.tracks[jobs[j]], options);
  });
  return splines;
}

std::set<std::string> MovingMarkers(const std::vector<CameraData>& cameras, double min_motion_px) {
  std::vector<const CameraData*> pointers;
  for (const CameraData& c : cameras) pointers.push_back(&c);
  return MovingMarkersOf(pointers, min_motion_px);
}

struct RmsDistanceFunction::Data {
  std::vector<Dlt> dlts;
  SyncScene scene;
};

RmsDistanceFunction::RmsDistanceFunction(const std::vector<CameraData>& cameras, const std::vector<Dlt>& dlts,
                                         const SyncOptions& options)
    : data_(std::make_shared<Data>()) {
  if (cameras.size() < 2 || dlts.size() != cameras.size() || options.reference < 0 ||
      options.reference >= static_cast<int>(cameras.size()))
    return;
  data_->dlts = dlts;
  const std::set<std::string> moving = MovingMarkers(cameras, options.min_motion_px);
  std::vector<std::shared_ptr<const FittedCamera>> fitted;
  for (const CameraData& c : cameras) {
    auto fit = std::make_shared<FittedCamera>();
    for (const Track& t : c.tracks) fit->markers.push_back(t.marker);
    fit->splines = FitTrackSplines(c, options.splines, &moving);
    fitted.push_back(std::move(fit));
  }
  const CamerasInMemory source(cameras);
  BuildScene(source, cameras[options.reference], fitted, data_->dlts, options.reference, moving, &data_->scene);
}

int RmsDistanceFunction::points() const { return static_cast<int>(data_->scene.points.size()); }

double RmsDistanceFunction::operator()(const std::vector<double>& offsets_s) const {
  const SyncScene& scene = data_->scene;
  if (static_cast<int>(offsets_s.size()) != scene.num_cameras) return kNaN;
  std::vector<ClockMapping> maps(scene.num_cameras);
  for (int c = 0; c < scene.num_cameras; ++c) maps[c].offset_s = offsets_s[c];
  int count = 0;
  double weight_sum = 0.0;
  const double sum = GlobalR2Sum(scene, maps, &count, &weight_sum);
  return count > 0 ? std::sqrt(sum / weight_sum) : kNaN;
}

namespace {

// The result's cameras, named and with their frame periods; false (with
// result->message) for inputs the search cannot run on.
bool StartResult(const CameraSource& source, const std::vector<Dlt>& dlts, const SyncOptions& options,
                 SyncResult* result) {
  std::string error;
  const int nc = static_cast<int>(source.size());
  result->tolerance_s = options.tolerance_s;
  if (!options.IsValid(&error)) {
    result->message = "bad sync options: " + error;
    return false;
  }
  if (nc < 2 || dlts.size() != source.size()) {
    result->message = "synchronisation needs at least 2 cameras, each with a DLT";
    return false;
  }
  if (options.reference < 0 || options.reference >= nc) {
    result->message = "the reference camera index is out of range";
    return false;
  }
  if (options.line_time_s.size() > 1 && static_cast<int>(options.line_time_s.size()) != nc) {
    result->message = std::to_string(options.line_time_s.size()) + " line times for " + std::to_string(nc) +
                      " cameras: give one for every camera, or one each";
    return false;
  }
  result->reference = options.reference;
  for (int c = 0; c < nc; ++c) {
    CameraSync cs;
    cs.name = source.Extent(c).name;
    cs.is_reference = c == options.reference;
    cs.frame_period_s = source.Extent(c).frame_period_s;
    cs.line_time_s = options.LineTime(c);
    result->cameras.push_back(cs);
    if (!(cs.frame_period_s > 0.0)) {
      result->message = cs.name + " has fewer than 2 consecutive frames: cannot tell its frame period";
      return false;
    }
  }
  return true;
}

// An honest answer, not an error: nothing moved, so no offset can be told.
void StaticScene(int static_markers, const SyncOptions& options, SyncResult* result) {
  result->ok = true;
  for (CameraSync& cs : result->cameras)
    if (!cs.is_reference) {
      cs.note = "no marker moves (" + std::to_string(static_markers) +
                " stand still): the offset cannot be told from a static scene";
      cs.candidates.push_back({0.0, kNaN});
      cs.ci95_s[0] = -kInf;
      cs.ci95_s[1] = kInf;
    }
  result->global_rms_distance = kNaN;
  DecideGenlock(options.tolerance_s, result);
}

// add(core_begin, core_end) with camera c's splines attached: c read whole
// (the core everything), or in parts of sync_span_s (each query time then
// counted in the one part whose core holds it).
bool ForEachPart(const CameraSource& source, int c, const SyncOptions& options, SyncLoader* loader, SyncScene* scene,
                 const std::function<void(double core_begin_s, double core_end_s)>& add, std::string* error) {
  std::shared_ptr<const FittedCamera> fit;
  if (loader->IsWhole(c)) {
    if (!loader->LoadFitted(c, {}, &fit, error)) return false;
    Attach(scene, c, fit);
    add(-kInf, kInf);
    return true;
  }
  const CameraData& extent = source.Extent(c);
  const double part = options.sync_span_s;
  for (double begin = extent.first_time_s; begin <= extent.last_time_s; begin += part) {
    const bool last_part = begin + part > extent.last_time_s;
    if (!loader->LoadFitted(c, {{begin - kSplineContextS, begin + part + kSplineContextS}}, &fit, error)) return false;
    Attach(scene, c, fit);
    add(begin == extent.first_time_s ? -kInf : begin, last_part ? kInf : begin + part);
  }
  return true;
}

// Steps 1 and 1b for camera c: its coarse curve over [lo, hi], and the
// seeds from the fine look at its best minima (coarse_scan.h). The fine look
// chooses which minima the hyperbola refines, and with a free rate finds
// their drift: where it would choose them all at rate 1 it is not needed,
// and the seeds are the minima themselves.
bool ScanCamera(const CameraSource& source, int c, double lo, double hi, const std::vector<int>& coarse_ids,
                const SyncOptions& options, SyncLoader* loader, SyncScene* scene,
                std::vector<std::pair<double, double>>* curve, std::vector<CoarseSeed>* seeds, std::string* error) {
  const double step = scene->frame_period_s[c];
  CoarseScan scan(lo, hi, step);
  const auto add_coarse = [&](double begin, double end) { scan.Add(*scene, coarse_ids, c, begin, end); };
  if (!ForEachPart(source, c, options, loader, scene, add_coarse, error)) return false;
  *curve = scan.Curve();
  const std::vector<int> minima = LocalMinima(*curve, kFineMinima);
  seeds->clear();
  if (!options.free_rate && minima.size() <= static_cast<size_t>(kMaxCandidates)) {
    for (int k : minima) seeds->push_back({ClockMapping{(*curve)[k].first}, (*curve)[k].second});
    return true;
  }
  std::vector<double> minima_s;
  for (int k : minima) minima_s.push_back((*curve)[k].first);
  FineLook look(*scene, coarse_ids, minima_s, step, lo, hi, options.free_rate ? kFineMaxDrift : 0.0);
  const auto add_fine = [&](double begin, double end) { look.Add(*scene, c, begin, end); };
  if (!ForEachPart(source, c, options, loader, scene, add_fine, error)) return false;
  *seeds = look.Seeds();
  return true;
}

// Steps 1 and 2 for camera c, paired with the reference: its allowed
// offsets, coarse curve and candidates; *map the best's clock.
bool PairwiseOffset(const CameraSource& source, int c, const std::vector<int>& coarse_ids,
                    const std::vector<TimeInterval>& windows, const SyncOptions& options, SyncLoader* loader,
                    SyncScene* scene, std::pair<double, double>* range, ClockMapping* map, SyncResult* result) {
  CameraSync& cs = result->cameras[c];
  const CameraData& ref_extent = source.Extent(options.reference);
  std::string& error = result->message;
  if (!AllowedOffsets(ref_extent, source.Extent(c), options, &range->first, &range->second)) {
    std::ostringstream os;
    os << cs.name << " cannot overlap " << ref_extent.name << " by " << 100 * options.min_overlap_fraction
       << "% of the shorter recording within the allowed offsets";
    error = os.str();
    return false;
  }
  std::vector<CoarseSeed> seeds;
  if (!ScanCamera(source, c, range->first, range->second, coarse_ids, options, loader, scene, &cs.curve, &seeds,
                  &error))
    return false;
  if (cs.curve.empty() || seeds.empty()) {
    error = "no marker is seen by " + cs.name + " and " + ref_extent.name + " at any allowed offset";
    return false;
  }
  // Around a candidate the slices look up to twice their widest window away.
  const double slice_margin = 2.0 * options.max_window_frames * cs.frame_period_s + kSplineContextS;
  const AttachAround attach = [&](const ClockMapping& from, const ClockMapping& to, std::string* e) {
    std::vector<TimeInterval> around = MappedWindows(windows, from, slice_margin);
    const std::vector<TimeInterval> other = MappedWindows(windows, to, slice_margin);
    for (size_t i = 0; i < around.size(); ++i)
      around[i] = {std::min(around[i].begin_s, other[i].begin_s), std::max(around[i].end_s, other[i].end_s)};
    std::shared_ptr<const FittedCamera> fit;
    if (!loader->LoadFitted(c, around, &fit, e)) return false;
    Attach(scene, c, fit);
    return true;
  };
  if (!RankCandidates(*scene, c, seeds, coarse_ids, options, attach, &cs.candidates, &error)) return false;
  map->offset_s = cs.candidates.front().offset_s;
  map->rate = cs.candidates.front().rate;
  if (cs.candidates.size() > 1) {
    std::ostringstream os;
    os.precision(6);
    os << cs.candidates.size() << " offsets fit nearly as well (";
    for (size_t i = 0; i < cs.candidates.size(); ++i) os << (i ? ", " : "") << cs.candidates[i].offset_s << " s";
    os << "), as a repetitive movement gives; narrow --max-offset to the one you expect";
    cs.note = os.str();
  }
  // This camera's parts are let go until the final stage.
  Attach(scene, c, std::make_shared<FittedCamera>());
  return true;
}

// The slice's points' reference times, each weighted by the curvature of
// its r^2 across the slice (what it adds to k^2: how much it pins the
// vertex); NaN without a convex one.
double PinnedAt(const SyncScene& scene, const Slice& slice) {
  double weighted_s = 0.0, weight = 0.0;
  for (size_t k = 0; k < slice.point_ids.size(); ++k) {
    const auto& row = slice.r2[k];
    const double curvature = row.front() + row.back() - 2.0 * row[kSliceGridPoints / 2];
    if (!(curvature > 0.0)) continue;
    weighted_s += curvature * scene.points[slice.point_ids[k]].t_ref;
    weight += curvature;
  }
  return weight > 0.0 ? weighted_s / weight : kNaN;
}

// Step 4 for camera c: the hyperbola at the joint optimum (others held
// there) and its bootstrap interval; the points it used go to the sets.
void FinalSlice(const SyncScene& scene, int c, const std::pair<double, double>& range, const SyncOptions& options,
                std::vector<ClockMapping>* maps, CameraSync* cs, std::set<int>* markers_used,
                std::set<int>* frames_used) {
  std::vector<int> all_ids(scene.points.size());
  for (size_t i = 0; i < all_ids.size(); ++i) all_ids[i] = static_cast<int>(i);
  std::vector<int> all_cams(scene.num_cameras);
  for (int k = 0; k < scene.num_cameras; ++k) all_cams[k] = k;
  const Slice slice = FitSlice(scene, *maps, all_cams, c, (*maps)[c].offset_s, options, all_ids);
  if (cs->note.empty()) cs->note = slice.note;
  cs->rate = (*maps)[c].rate;
  if (slice.note.empty()) {
    cs->offset_s = slice.fit.t0_s;
    cs->sigma = slice.fit.sigma;
    cs->k = slice.fit.k;
    cs->pinned_at_s = PinnedAt(scene, slice);
    if (!BootstrapInterval(scene, slice, options, cs->ci95_s) && cs->note.empty())
      cs->note = "the 95% interval is wider than the fitted window: the offset is only loosely pinned";
    const double period = cs->frame_period_s;
    if (cs->note.empty() && (cs->offset_s < range.first + period || cs->offset_s > range.second - period))
      cs->note = "the best offset lies at the edge of the allowed range; widen --max-offset";
  } else {
    cs->offset_s = (*maps)[c].offset_s;
    cs->ci95_s[0] = range.first;
    cs->ci95_s[1] = range.second;
    if (!slice.mean_r2.empty() && !std::isnan(slice.mean_r2[kSliceGridPoints / 2]))
      cs->sigma = std::sqrt(slice.mean_r2[kSliceGridPoints / 2]);
  }
  if (cs->candidates.empty()) cs->candidates.push_back({cs->offset_s, cs->sigma, cs->rate});
  cs->candidates.front().offset_s = cs->offset_s;
  cs->candidates.front().rate = cs->rate;
  (*maps)[c].offset_s = cs->offset_s;
  for (int id : slice.point_ids) {
    markers_used->insert(scene.points[id].marker);
    frames_used->insert(scene.points[id].frame);
  }
}

// The cameras at their observations' instants for some line times, and
// the loader that reads and fits them; both made again when the line times
// change.
class CamerasAtInstants {
 public:
  CamerasAtInstants(const CameraSource& stamped, const SyncOptions& options, const std::vector<double>& line_times)
      : stamped_(stamped), options_(options) {
    Reset(line_times);
  }
  void Reset(const std::vector<double>& line_times) {
    loader_.reset();
    source_ = std::make_unique<RollingShutterCameras>(stamped_, line_times);
    loader_ = std::make_unique<SyncLoader>(*source_, options_);
  }
  const CameraSource& source() const { return *source_; }
  SyncLoader* loader() { return loader_.get(); }

 private:
  const CameraSource& stamped_;
  const SyncOptions& options_;
  std::unique_ptr<RollingShutterCameras> source_;
  std::unique_ptr<SyncLoader> loader_;
};

// A line time has settled when changing it by what the last refinement did
// moves an observation at row kSettleRows by less than kSettledS.
constexpr double kSettleRows = 1000.0;
constexpr double kSettledS = 1e-7;
constexpr int kMaxLineTimeRounds = 4;

// Free line times: the joint refinement estimated them to first order from
// splines at the scene's line times; the scene is made again from splines
// at the estimates and refined again until they settle. On return the
// mappings carry the line times the scene's splines are at.
bool SettleLineTimes(const std::vector<Dlt>& dlts, const SyncOptions& options, const std::vector<TimeInterval>& windows,
                     CamerasAtInstants* at, SyncScene* scene, std::vector<ClockMapping>* maps, SyncResult* result) {
  const int nc = scene->num_cameras;
  for (int round = 0; round < kMaxLineTimeRounds; ++round) {
    double moved_s = 0.0;
    std::vector<double> line_times(nc);
    for (int c = 0; c < nc; ++c) {
      line_times[c] = (*maps)[c].line_time_s;
      moved_s = std::max(moved_s, std::abs(line_times[c] - scene->LineTime(c)) * kSettleRows);
    }
    if (moved_s < kSettledS) break;
    at->Reset(line_times);
    *scene = SyncScene();
    int static_markers = 0;
    if (!BuildSearchScene(at->source(), dlts, options, windows, at->loader(), scene, &static_markers,
                          &result->message) ||
        !AttachAtMappings(at->source(), *maps, windows, options, at->loader(), scene, &result->message))
      return false;
    scene->line_time_s = line_times;
    if (!RefineJointly(*scene, options, maps, &result->message)) return false;
  }
  for (int c = 0; c < nc; ++c) {
    (*maps)[c].line_time_s = scene->LineTime(c);
    result->cameras[c].line_time_s = scene->LineTime(c);
    result->cameras[c].line_time_estimated = options.LineTimeFree(c);
  }
  return true;
}

// A line time is determined when its 95% interval is narrower than this
// part of the longest it could be: a readout of one frame period over the
// rows down to the lowest marker seen.
constexpr double kLineTimeWidthFraction = 0.2;

// With free rates or line times: their 95% intervals from the joint
// bootstrap, and each offset's interval widened to hold the joint
// replicates' (which include the line times' error). False where the
// bootstrap could not measure them.
bool JointIntervals(const SyncScene& scene, const std::vector<ClockMapping>& maps, const SyncOptions& options,
                    SyncResult* result) {
  std::vector<JointInterval> ci;
  const bool measured = BootstrapJoint(scene, maps, options, &ci);
  if (!measured) return false;
  for (int c = 0; c < scene.num_cameras; ++c) {
    CameraSync& cs = result->cameras[c];
    if (options.free_rate) std::copy(ci[c].rate.begin(), ci[c].rate.end(), cs.rate_ci95);
    if (options.LineTimeFree(c)) std::copy(ci[c].line_time_s.begin(), ci[c].line_time_s.end(), cs.line_time_ci95);
    if (cs.is_reference || !options.AnyLineTimeFree()) continue;
    cs.ci95_s[0] = std::min(cs.ci95_s[0], ci[c].offset_s[0]);
    cs.ci95_s[1] = std::max(cs.ci95_s[1], ci[c].offset_s[1]);
  }
  return true;
}

// Why camera c's estimated line time is not trusted ("" when it is): its
// interval (the calibration's share included) too wide for the rows its
// markers span, or at the longest a frame allows.
std::string LineTimeDoubt(const SyncScene& scene, int c, bool measured, const CameraSync& cs) {
  if (!measured) return "the refinements of resampled points did not converge";
  const RowsSeen rows = RowsSeenBy(scene, c);
  const double longest = LongestLineTime(scene, c);
  std::ostringstream why;
  const double width = cs.line_time_ci95[1] - cs.line_time_ci95[0];
  if (std::abs(cs.line_time_s) >= 0.99 * kLineTimeLimitFraction * longest)
    why << "it reaches the longest line time a frame allows (a readout of one frame down to row "
        << std::lround(rows.lowest_px) << ")";
  else if (!(width < kLineTimeWidthFraction * longest))
    why << "its 95% interval is " << std::lround(100 * width / longest)
        << "% of the longest line time a frame allows (a readout of one frame down to row "
        << std::lround(rows.lowest_px) << ")";
  if (why.str().empty()) return "";
  // The calibration's share (calibration_interval.h) is most of the width
  // when its 95% half-width exceeds half the interval's half-width.
  const double calibration_half = 1.96 * cs.calibration_line_time_sigma_s;
  if (rows.span_px < 100)
    why << ": the markers span only " << std::lround(rows.span_px) << " rows, too few to tell it from the offset";
  else if (calibration_half > 0.25 * width)
    why << ": mostly the calibration's error (its share +/-" << std::lround(100 * calibration_half / longest)
        << "% of that limit), which a line time can take up; estimate only the line times you do not know, or "
           "calibrate more precisely";
  else
    why << ": the motion does not tell it from the offset";
  return why.str();
}

// Each estimated line time judged (LineTimeDoubt); the offsets, which
// share the line times' error, are undetermined with any doubted one.
void JudgeLineTimes(const SyncScene& scene, const SyncOptions& options, bool measured, SyncResult* result) {
  std::string undetermined;
  for (int c = 0; c < scene.num_cameras; ++c) {
    CameraSync& cs = result->cameras[c];
    if (!options.LineTimeFree(c)) continue;
    cs.line_time_note = LineTimeDoubt(scene, c, measured, cs);
    if (undetermined.empty() && !cs.line_time_note.empty())
      undetermined = "it cannot be told apart from " + cs.name + "'s line time: " + cs.line_time_note;
  }
  for (CameraSync& cs : result->cameras)
    if (!cs.is_reference && cs.note.empty()) cs.note = undetermined;
}

}  // namespace

SyncResult FindOffsets(const CameraSource& stamped, const std::vector<Dlt>& dlts, const SyncOptions& options,
                       const CalibrationUncertainty* calibration) {
  SyncResult result;
  if (!StartResult(stamped, dlts, options, &result)) return result;
  const int nc = static_cast<int>(stamped.size()), ref = options.reference;
  std::vector<double> line_times(nc);
  for (int c = 0; c < nc; ++c) line_times[c] = options.LineTime(c);
  CamerasAtInstants at(stamped, options, line_times);
  const std::vector<TimeInterval> windows = SyncWindows(stamped.Extent(ref), options);
  SyncScene scene;
  int static_markers = 0;
  if (!BuildSearchScene(at.source(), dlts, options, windows, at.loader(), &scene, &static_markers, &result.message))
    return result;
  scene.line_time_s = line_times;
  if (scene.points.empty() && static_markers > 0) {
    StaticScene(static_markers, options, &result);
    return result;
  }
  if (scene.points.empty()) {
    result.message = "no marker is tracked (in runs of at least " + std::to_string(options.splines.min_run_samples) +
                     " frames) by " + result.cameras[ref].name + " and another camera";
    return result;
  }
  // Steps 1 and 2: every camera paired with the reference.
  const std::vector<int> coarse_ids = CoarsePointIds(scene, options.coarse_max_frames);
  std::vector<ClockMapping> maps(nc);
  for (int c = 0; c < nc; ++c) maps[c].line_time_s = line_times[c];
  std::vector<std::pair<double, double>> range(nc);
  for (int c = 0; c < nc; ++c)
    if (c != ref && !PairwiseOffset(at.source(), c, coarse_ids, windows, options, at.loader(), &scene, &range[c],
                                    &maps[c], &result))
      return result;
  if (!AttachAtMappings(at.source(), maps, windows, options, at.loader(), &scene, &result.message)) return result;
  // Step 3: three or more cameras, free rates or free line times, jointly.
  const bool free_line_times = options.AnyLineTimeFree();
  if ((nc > 2 || options.free_rate || free_line_times) && !RefineJointly(scene, options, &maps, &result.message))
    return result;
  if (free_line_times && !SettleLineTimes(dlts, options, windows, &at, &scene, &maps, &result)) return result;
  // Step 4: per camera, the hyperbola at the optimum and its interval.
  std::set<int> markers_used;
  std::set<int> frames_used;
  for (int c = 0; c < nc; ++c)
    if (c != ref) FinalSlice(scene, c, range[c], options, &maps, &result.cameras[c], &markers_used, &frames_used);
  const bool measured = (options.free_rate || free_line_times) && JointIntervals(scene, maps, options, &result);
  if (calibration != nullptr && calibration->Describes(dlts.size())) {
    const std::vector<CalibrationShare> share = CalibrationShares(scene, *calibration, maps, options);
    for (int c = 0; c < nc; ++c) {
      result.cameras[c].calibration_sigma_s = share[c].offset_s;
      result.cameras[c].calibration_rate_sigma = share[c].rate;
      result.cameras[c].calibration_line_time_sigma_s = share[c].line_time_s;
    }
    WidenIntervals(share, &result);
    result.interval_includes_calibration = true;
  }
  if (free_line_times) JudgeLineTimes(scene, options, measured, &result);
  result.ok = true;
  result.ambiguous = false;
  result.determined = true;
  for (const CameraSync& cs : result.cameras) {
    result.ambiguous |= cs.candidates.size() > 1;
    result.determined &= cs.is_reference || cs.note.empty();
  }
  result.frames_used = static_cast<int>(frames_used.size());
  result.markers_used = static_cast<int>(markers_used.size());
  // R at the final mappings over every point any camera pairs with the reference.
  int count = 0;
  double weight_sum = 0.0;
  const double sum = GlobalR2Sum(scene, maps, &count, &weight_sum);
  result.global_rms_distance = count > 0 ? std::sqrt(sum / weight_sum) : kNaN;
  result.noise_rms_distance = NoiseRmsDistance(scene, maps);
  result.residual_note = UnexplainedResidualNote(result.global_rms_distance, result.noise_rms_distance);
  DecideGenlock(options.tolerance_s, &result);
  return result;
}

}  // namespace dltsync
