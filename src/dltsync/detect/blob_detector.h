// Round markers as blobs: bright (retro-reflective under a ring light) or
// dark (painted) discs, at sub-pixel accuracy.
//
// A pixel belongs to a blob when it stands min_contrast grey levels above
// (bright) or below (dark) the local background, the image box-filtered
// over background_window_px. Connected regions (OpenCV) within the area
// bounds whose area fills at least min_fill of the circle that encloses them
// (a disc 0.85-1 once pixelated; a square 0.64-0.78, which keeps the white
// cells of AprilTags out) are blobs. The centre is the contrast-weighted
// centroid over the disc and a 2 px ring around it,
//     c = sum_i w_i x_i / sum_i w_i,  w_i = max(0, +-(I_i - b)),
// with b the plane fitted to the grey levels of the ring beyond that (a
// sloping background does not pull the centre): for a disc of any radially
// symmetric profile, blurred or not, that is the disc's centre.
// (A sphere's image is an ellipse whose centre lies off the projection of
// the sphere's centre by about (r / Z)^2 times its distance from the image
// centre: 0.01 px for a 3 cm sphere 7 m away, 500 px off-axis.)
// Units: pixels, OpenCV convention (0 at the first pixel's centre).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "dltsync/core/image.h"

namespace dltsync {

struct BlobOptions {
  bool bright = true;
  double min_contrast = 40.0;  // grey levels from the local background
  int background_window_px = 41;
  // Blobs of 20 px and more (a radius of 2.5 px): smaller ones cannot be
  // told from squares (a tag's white cell) by their shape.
  double min_area_px = 20.0, max_area_px = 4000.0;
  double min_fill = 0.8;

  bool IsValid(std::string* error) const;
};

struct Blob {
  Eigen::Vector2d centre_px;
  double area_px = 0.0;
  double radius_px = 0.0;  // of the enclosing circle
  double contrast = 0.0;   // peak, grey levels
};

// The blobs of an image, in no particular order.
std::vector<Blob> DetectBlobs(const GrayView& image, const BlobOptions& options);

}  // namespace dltsync
