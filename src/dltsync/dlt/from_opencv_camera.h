// The DLT of a camera given in OpenCV's model (core/opencv_camera.h).
//
// L1..L11 are exact: P = K [R | t], scaled so that P(3,4) = 1, is the
// 11-parameter DLT (u* = (L1 x + ... + L4) / (L9 x + ... + 1), ...), the
// ideal image position of the pinhole. Where the camera has distortion, the
// 16-parameter DLT's correction (core/dlt_types.h: observed -> ideal, about
// the principal point of L1..L11) is fitted to OpenCV's model by linear
// least squares (the correction is linear in L12..L16): observed positions
// on a 40 x 40 grid over the whole image, corners included, each with the
// ideal position OpenCV's model distorts to it (by Newton's method). The
// two models are not one family (OpenCV distorts the ideal position by a
// polynomial in its radius, the DLT corrects the observed one by a
// polynomial in the observed radius), so the fit has an error, reported
// over that grid in pixels: small for gentle lenses, pixels for strong ones.
#pragma once

#include "dltsync/core/dlt_types.h"
#include "dltsync/core/opencv_camera.h"

namespace dltsync {

struct DistortionFitReport {
  int samples = 0;      // grid positions fitted (0: no distortion, nothing fitted)
  double rms_px = 0.0;  // |corrected observed - ideal| over them, RMS
  double max_px = 0.0;  // and the largest
};

Dlt DltFromOpenCvCamera(const OpenCvCamera& camera, DistortionFitReport* fit);

}  // namespace dltsync
