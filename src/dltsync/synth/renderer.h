// Renders one camera's frames of a synthetic scene, and their ground truth.
//
// Each pixel (u, v) is the mean of supersampling^2 samples at
// (u + (i + 0.5) / n - 0.5, v + (j + 0.5) / n - 0.5): its ray (distortion
// undone exactly) meets each plate's plane, and the plate's AprilTag pattern
// gives the sample's grey. Plates are painted far to near; motion blur
// averages blur_samples instants over the exposure; interlaced fields are
// rendered at their own instants and woven; with a rolling shutter each row
// is rendered at its own instant. Then a slow lighting gain, Gaussian sensor
// noise (seeded by scene seed, camera and frame: deterministic) and rounding.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "dltsync/core/image.h"
#include "dltsync/synth/body.h"
#include "dltsync/synth/scene.h"

namespace dltsync {

// One sample of a camera's clock: a frame, or a field of an interlaced frame.
struct RenderSample {
  int index = 0;             // 0-based, fields counted separately (as detect splits them)
  int frame = 0;             // the video frame it belongs to
  int field_parity = -1;     // -1 progressive; else 0 (even rows) or 1 (odd rows)
  double time_s = 0.0;       // on the camera's own clock
  double true_time_s = 0.0;  // on the reference clock
};

class Renderer {
 public:
  Renderer(const SynthScene& scene, int camera);
  ~Renderer();

  int num_frames() const;
  // The samples (1 per frame, or 2 fields) of video frame k.
  std::vector<RenderSample> Samples(int k) const;
  void RenderFrame(int k, GrayImage* image) const;

  // Truth at a sample: the landmark positions at its instant (the first
  // row's, with a rolling shutter), and their image positions (distortion
  // included; with a rolling shutter, where the row that sees a landmark saw
  // it, at that row's instant).
  // visible[i] is false when behind the camera, outside the image, or the
  // plate faces away.
  struct LandmarkTruth {
    std::array<Eigen::Vector3d, kNumLandmarks> point_in_world;
    std::array<Eigen::Vector2d, kNumLandmarks> uv_px;
    std::array<bool, kNumLandmarks> visible;
  };
  LandmarkTruth Truth(const RenderSample& sample) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dltsync
