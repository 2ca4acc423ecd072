// Renders one camera's frames of a synthetic scene, and their ground truth.
//
// Each pixel (u, v) is the mean of N = supersampling^2 samples at
// (u + x_k - 0.5, v + y_k - 0.5), (x_k, y_k) = ((k + 0.5) / N,
// frac((g k + 0.5) / N)), a rank-1 lattice whose N points fall in N distinct
// rows and columns of the pixel (renderer.cc: g): its ray (distortion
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

// A pixel's n^2 sample positions in [0, 1)^2: the rank-1 lattice
//     p_k = ((k + 1/2) / N, frac((g k + 1/2) / N)),  k = 0 .. N - 1, N = n^2,
// with g (coprime with N) the generator whose points lie farthest apart on
// the unit torus. Its N points fall in N distinct columns and N distinct
// rows of the pixel, where a regular n x n grid has n of each: an edge along
// either axis cuts off a share of the samples in steps of 1 / N of a pixel,
// not 1 / n. A grid of 4 x 4 put such an edge up to 1/8 px off, the same in
// every row: on a clean render of the tumble, the calibration object's
// nearly square-on tags came out 0.06-0.09 px RMS from their true centres,
// 0.015-0.04 px with this lattice.
std::vector<Eigen::Vector2d> PixelLattice(int n);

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
