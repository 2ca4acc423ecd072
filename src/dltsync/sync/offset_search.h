// The time offsets between cameras that minimise the DLT reconstruction
// residual (Yeadon & King, "A method for synchronising digitised video data").
//
// For candidate mappings t_ref = rate_i * t_i + offset_i of every camera i
// onto the reference clock, every marker at every reference frame time is
// reconstructed from the cameras' spline-interpolated u, v (dlt/reconstruct.h)
// and R, the RMS over those points of their RMS plane distance r, is the
// objective. Steps:
//   1. a coarse scan of R over each camera's allowed offsets, paired with the
//      reference (step: one frame of that camera, on a subset of frames);
//      its best local minima looked at again on an eighth of that step and,
//      with a free rate, along lines of the drift a camera's clock may have
//      (coarse_scan.h FineLook), which ranks them free of the grid's phase;
//   2. the best of those seeds refined by fitting the hyperbola
//      R^2 = sigma^2 + k^2 (t - t0)^2 in a window around each, widened until
//      R doubles at its edges (with a free rate, at the clock through groups
//      of frames' own hyperbolas); those whose R is within ambiguity_ratio
//      of the best are reported as candidates (repetitive motion);
//   3. with 3 or more cameras, or a free rate, every offset (and rate) jointly
//      by non-linear least squares over offsets and 3D points (Ceres), from
//      the pairwise estimates;
//   4. per camera, the hyperbola at the joint optimum (others held there)
//      gives offset_s, sigma and k, and a block bootstrap over reference
//      frames gives the 95% interval, widened by the calibration's share
//      where the control points are given.
// A reference recording longer than SyncOptions::sync_span_s contributes
// its reference frames from windows spread over it, and the cameras are read
// in parts (CameraSource), so memory does not grow with the recording.
// Units: seconds, pixels, object units. Preconditions: one Dlt per camera.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "dltsync/core/camera_source.h"
#include "dltsync/core/digitised.h"
#include "dltsync/core/dlt_types.h"
#include "dltsync/core/sync_types.h"
#include "dltsync/dlt/calibrate.h"
#include "dltsync/spline/track_spline.h"
#include "dltsync/spline/track_spline_cache.h"

namespace dltsync {

struct CalibrationUncertainty;  // sync/calibration_interval.h

struct SyncOptions {
  int reference = 0;  // index of the reference camera
  // Bound on |offset_s| of every camera, s. Infinity: every offset that
  // keeps min_overlap_fraction of the shorter recording overlapping.
  double max_offset_s = std::numeric_limits<double>::infinity();
  double min_overlap_fraction = 0.5;
  // Estimate each camera's clock rate too (a clock off by some ppm).
  bool free_rate = false;
  // Rolling shutters, s a row (core/rolling_shutter.h): empty for global
  // shutters, one value for every camera, or one per camera; NaN for a line
  // time to estimate (from 0) jointly with the offsets. The search works on
  // the observations' instants; the result's mappings carry the line times.
  std::vector<double> line_time_s;
  // Camera c's line time as given (0 where it is to be estimated), and
  // whether it is to be estimated.
  double LineTime(int c) const { return LineTimeFree(c) ? 0.0 : GivenLineTime(c); }
  bool LineTimeFree(int c) const { return std::isnan(GivenLineTime(c)); }
  bool AnyLineTimeFree() const;
  // Genlock tolerance, s.
  double tolerance_s = 0.0005;
  // A second minimum whose sigma is below ambiguity_ratio times the best
  // sigma "fits nearly as well": the offset is then ambiguous.
  double ambiguity_ratio = 1.25;
  // Block bootstrap for the 95% interval: replicates and seed. 0 replicates
  // skips it (the interval is then [offset, offset]: never use for verdicts).
  int bootstrap_replicates = 400;
  std::uint32_t seed = 1;
  // With free_rate or a free line time, their intervals (and the offsets'
  // share of the line times' error): this many joint refinements of
  // resampled points (bootstrap.h), each a full solve.
  int rate_bootstrap_replicates = 100;
  // Reference frames used in the coarse scan (evenly spread); the refinement
  // uses all of them.
  int coarse_max_frames = 100;
  // The hyperbola window grows from one frame until R doubles at its edges,
  // up to this many frames each side; if R rises by less than
  // min_relative_rise over it, the motion does not pin the offset down.
  int max_window_frames = 16;
  double min_relative_rise = 0.1;
  // Markers whose image position ranges (5-95%) less than this in every
  // camera are static (a calibration object) and left out of R, px.
  double min_motion_px = 2.0;
  TrackSplineOptions splines;
  // Long recordings: the sync looks at sync_span_s of the reference's
  // recording at most, so that its memory does not grow with the length. A
  // reference up to that long is used whole; a longer one through
  // sync_windows windows of sync_span_s / sync_windows each, spread evenly
  // over it. The other cameras are read around those windows, and for the
  // coarse scan (which must look at every allowed offset) in parts of
  // sync_span_s, one at a time. A camera up to sync_span_s long is read once,
  // whole.
  double sync_span_s = 60.0;
  int sync_windows = 6;
  // The calibration refined jointly with the timing, the world frame held
  // by the control points or, without them, by the given DLTs
  // (sync/calibration_refinement.h); survey_sigma: the control
  // points' survey uncertainty, object units (0.5 mm in metres). kAuto, the
  // default, refines where the calibration's error has somewhere to hide
  // that the control points cannot see. Where some camera's DLT has
  // distortion terms: the control points fit them where they are, out to
  // the frame's corners, and where the moving markers are, the model can
  // leave an error of the detections' size that only the markers show (the
  // rendered wide-angle lens: 0.032 ms mean error from the control points
  // alone, 0.010 refined, over 4 trials). Where a line time is free: a DLT
  // error that changes with the row looks like a line time (rendered
  // rolling shutters, 4 trials each: one camera's free 0.055 to 0.042 ms,
  // interlaced 0.122 to 0.098; both free, 3 of 4 undetermined to 1 of 4).
  // Otherwise it is not tried by default: on the rendered evaluation it
  // raised the held-out DLT error in most trials (the moving tags' own
  // biases pull the DLTs). Nor without control points (the given DLTs then
  // the prior, dlt_prior_px): it mends the Pose2Sim trial (mean error 14.2
  // to 7.5 ms) but moves the caliscope webcams' offsets away from their
  // timestamps (README).
  enum class Refinement { kOff, kOn, kAuto };
  Refinement refine_calibration = Refinement::kAuto;
  double survey_sigma = 0.0005;
  // Without control points the given DLTs hold the world frame: their
  // images of points where the moving markers are, trusted to within this
  // many px per coordinate (calibration_refinement.h).
  double dlt_prior_px = 1.0;
  // When given (with the options of `splines`), the splines of every camera
  // read whole are taken from it and kept in it, so that a later stage (the
  // reconstruction) does not fit them again. Not owned; may be null.
  TrackSplineCache* spline_cache = nullptr;

  bool IsValid(std::string* error) const;
  // line_time_s's entry for camera c (0 when empty).
  double GivenLineTime(int c) const { return line_time_s.empty() ? 0.0 : line_time_s[line_time_s.size() == 1 ? 0 : c]; }
};

// Camera i of source and dlts[i] belong together; names come from the
// source. The cameras are read (core/camera_source.h) as each stage needs
// them: a recording spooled to disk is never whole in memory. With
// calibration (the control points camera c's DLT was calibrated from, and
// the refinement's covariance where it made them), each interval also
// includes the calibration's share of the error
// (sync/calibration_interval.h). Never throws for bad data: result.ok =
// false and result.message say why.
SyncResult FindOffsets(const CameraSource& source, const std::vector<Dlt>& dlts, const SyncOptions& options,
                       const CalibrationUncertainty* calibration = nullptr);
// The reference times the sync uses (see SyncOptions::sync_span_s).
std::vector<TimeInterval> SyncWindows(const CameraData& reference, const SyncOptions& options);

// R (eq. 5) as a function of the offsets (every rate 1): the RMS over the
// reference points of their RMS plane distance, the objective FindOffsets
// minimises, for plotting it or timing one evaluation. Construction fits the
// splines; each call reconstructs every reference point. NaN for offsets at
// which no point is covered by another camera, or for unusable input.
class RmsDistanceFunction {
 public:
  RmsDistanceFunction(const std::vector<CameraData>& cameras, const std::vector<Dlt>& dlts, const SyncOptions& options);
  double operator()(const std::vector<double>& offsets_s) const;  // offsets_s[reference] should be 0
  int points() const;                                             // reference points
 private:
  struct Data;
  std::shared_ptr<Data> data_;
};

// The splines that FindOffsets fits for one camera: one TrackSpline per
// track of camera, same order (the tracks shared out over the cores); with
// `only`, the tracks of other markers are left empty (not fitted).
// With a cache, the splines are found there or fitted with the cache's
// options, and fitted ones kept when keep (camera: the index they are kept under).
std::vector<TrackSpline> FitTrackSplines(const CameraData& camera, const TrackSplineOptions& options,
                                         const std::set<std::string>* only = nullptr, TrackSplineCache* cache = nullptr,
                                         int camera_index = 0, bool keep = false);
// The markers whose image moves by at least min_motion_px in some camera
// (SyncOptions::min_motion_px): the ones that can tell time.
std::set<std::string> MovingMarkers(const std::vector<CameraData>& cameras, double min_motion_px);

}  // namespace dltsync
