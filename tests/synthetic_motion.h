// Analytic ground truth for the numeric tests: cameras with known DLTs and a
// 15-point body whose 3D motion is a closed-form function of time, sampled by
// each camera at its own frame times with a known offset, rate and noise.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "dltsync/core/digitised.h"
#include "dltsync/core/dlt_types.h"
#include "dltsync/core/random_draws.h"
#include "dltsync/dlt/calibrate.h"
#include "dltsync/sync/offset_bound.h"
#include "dltsync/synth/scene.h"

namespace dltsync::testing {

// A pinhole camera at centre_in_world looking at target, as a DLT: the
// renderer's camera model (synth/scene.h), 1280 x 720, principal point at
// the image centre.
inline Dlt LookAtDlt(const Eigen::Vector3d& centre, const Eigen::Vector3d& target, double focal_px = 1400.0) {
  SynthCamera camera;
  camera.position = centre;
  camera.look_at = target;
  camera.focal_px = focal_px;
  return camera.TrueDlt();
}

// Cameras around a high bar at 2.5 m, 7-9 m away.
inline std::vector<Dlt> GymCameras(int count) {
  const Eigen::Vector3d target(0, 0, 2.0);
  const std::vector<Eigen::Vector3d> centres = {{0.5, -9, 1.6}, {7, -6, 1.4}, {-6, -7, 2.5}, {-8, 2, 1.5}};
  std::vector<Dlt> dlts;
  for (int i = 0; i < count; ++i) dlts.push_back(LookAtDlt(centres[i], target));
  return dlts;
}

using Motion = std::function<Eigen::Vector3d(int marker, double t_s)>;
constexpr int kNumLandmarks = 15;

// A body of 15 points rigidly circling a bar at 2.5 m (about the y axis),
// with an angular speed that varies without repeating, and its own
// articulation (the hips flexing) so the shape changes too.
inline Eigen::Vector3d GiantCircleLandmark(int m, double t, bool exactly_periodic) {
  // Landmarks in the body frame: the hands on the bar at the origin, the
  // body hanging along -z, spread in y (left/right) and x (front/back).
  static const double body[kNumLandmarks][3] = {
      {0.05, -0.2, 0.0},   {0.05, 0.2, 0.0},   {0.0, -0.2, -0.3},  {0.0, 0.2, -0.3},   {0.0, -0.2, -0.6},
      {0.0, 0.2, -0.6},    {0.1, 0.0, -0.45},  {0.0, -0.15, -1.1}, {0.0, 0.15, -1.1},  {0.05, -0.12, -1.55},
      {0.05, 0.12, -1.55}, {0.0, -0.1, -1.95}, {0.0, 0.1, -1.95},  {0.1, -0.1, -2.05}, {0.1, 0.1, -2.05}};
  Eigen::Vector3d p(body[m][0], body[m][1], body[m][2]);
  double angle;
  if (exactly_periodic) {
    angle = 2 * M_PI * t / 1.6;
  } else {
    angle = 2 * M_PI * t / 1.6 + 0.6 * std::sin(0.9 * t) + 0.25 * std::sin(2.3 * t + 0.4);
    // Hip flexion: the legs (below -1.0) swing about the hip line.
    if (p.z() < -1.0) {
      const double flex = 0.35 * std::sin(1.7 * t) + 0.2 * std::sin(3.1 * t + 1.0);
      const double dz = p.z() + 1.0;
      p = Eigen::Vector3d(p.x() - dz * std::sin(flex), p.y(), -1.0 + dz * std::cos(flex));
    }
  }
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return Eigen::Vector3d(0, 0, 2.5) + rot * p;
}

// A frame of 24 control points around the bar (as the giant-circles
// object), 6 x 2 x 2.2 m.
inline std::vector<Eigen::Vector3d> ControlFrame() {
  std::vector<Eigen::Vector3d> points;
  for (double x : {-3.0, -1.0, 1.0, 3.0})
    for (double y : {-1.0, 1.0})
      for (double z : {0.4, 1.5, 2.6}) points.emplace_back(x, y, z);
  return points;
}

// The control frame as camera `truth` sees it, each image position off by
// N(0, noise_px^2) per coordinate (frozen, as a static tag's detection
// bias), named cp0, cp1, ...
inline std::vector<ControlPointObservation> ObservedControlFrame(const Dlt& truth, double noise_px, std::mt19937* rng) {
  std::normal_distribution<double> noise(0.0, noise_px);
  std::vector<ControlPointObservation> observed;
  for (const Eigen::Vector3d& point : ControlFrame()) {
    const Eigen::Vector2d uv = truth.Project(point) + DrawVector2(noise, *rng);
    observed.push_back({"cp" + std::to_string(observed.size()), point, uv});
  }
  return observed;
}

// The giant circles' truth for the Cramer-Rao bound (sync/offset_bound.h):
// every landmark seen by every camera at every frame of fps over
// duration_s; camera c's frame f is the reference instant f / fps +
// offsets[c] (kept away from the recording's ends). still: the body at its
// pose of t = 0 throughout.
inline std::vector<BoundTrack> GiantCircleBoundTracks(const std::vector<double>& offsets, double duration_s,
                                                      bool still = false, double fps = 50.0) {
  std::vector<BoundTrack> tracks(kNumLandmarks);
  const int frames = static_cast<int>(std::round(duration_s * fps));
  for (int m = 0; m < kNumLandmarks; ++m) {
    BoundTrack& track = tracks[m];
    track.seen_at_s.resize(offsets.size());
    for (int f = 0; f < frames; ++f) {
      const double t = f / fps;
      track.ref_times_s.push_back(t);
      track.positions.push_back(GiantCircleLandmark(m, still ? 0.0 : t, false));
      for (size_t c = 1; c < offsets.size(); ++c)
        if (t + offsets[c] > 0.05 && t + offsets[c] < duration_s - 0.1) track.seen_at_s[c].push_back(t + offsets[c]);
    }
  }
  return tracks;
}

struct Sampling {
  double fps = 50.0;
  double duration_s = 10.0;
  double offset_s = 0.0;  // true: camera time t happened at rate * t + offset on the reference clock
  double rate = 1.0;
  double noise_px = 0.0;  // Gaussian, per coordinate
  std::uint32_t seed = 1;
  // Rolling shutter (core/rolling_shutter.h): row v of frame t is seen at
  // camera time t + line_time_s * v.
  double line_time_s = 0.0;
};

// Where a rolling-shutter camera sees marker m of frame t (camera time):
// the row sets the instant, found by iterating from the frame's instant.
template <typename Project>
Eigen::Vector2d SeenAtItsRow(const Project& project, const Motion& motion, int m, double t, const Sampling& s,
                             double* instant_s = nullptr) {
  Eigen::Vector2d uv = project(motion(m, s.rate * t + s.offset_s));
  for (int it = 0; it < 6 && s.line_time_s != 0.0; ++it)
    uv = project(motion(m, s.rate * (t + s.line_time_s * uv.y()) + s.offset_s));
  if (instant_s) *instant_s = s.rate * (t + s.line_time_s * uv.y()) + s.offset_s;
  return uv;
}

// Where a camera sees a world point, px.
using Projection = std::function<Eigen::Vector2d(const Eigen::Vector3d&)>;

inline CameraData SampleCamera(const std::string& name, const Projection& project, const Motion& motion,
                               const Sampling& s) {
  std::mt19937 rng(s.seed);
  std::normal_distribution<double> noise(0.0, s.noise_px);
  std::vector<DigitisedRow> rows;
  const int frames = static_cast<int>(std::round(s.duration_s * s.fps));
  for (int f = 0; f < frames; ++f) {
    const double t = f / s.fps;
    for (int m = 0; m < kNumLandmarks; ++m) {
      const Eigen::Vector2d uv = SeenAtItsRow(project, motion, m, t, s);
      rows.push_back({f, t, "tag" + std::to_string(m), uv.x() + (s.noise_px > 0 ? noise(rng) : 0.0),
                      uv.y() + (s.noise_px > 0 ? noise(rng) : 0.0)});
    }
  }
  CameraData cam;
  DigitisedIssues issues;
  std::string error;
  BuildCameraData(name, rows, &cam, &issues, &error);
  return cam;
}

inline CameraData SampleCamera(const std::string& name, const Dlt& dlt, const Motion& motion, const Sampling& s) {
  return SampleCamera(
      name, [&dlt](const Eigen::Vector3d& x) { return dlt.Project(x); }, motion, s);
}

}  // namespace dltsync::testing
