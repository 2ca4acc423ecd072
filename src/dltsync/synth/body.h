// The moving body: 15 landmarks of the method (wrists, elbows, shoulders,
// hips, knees, ankles, toes, left and right, and the centre of the head) on
// an articulated sagittal-plane figure, performing one of four movements
// modelled on the paper's: a vault (run, then flight with a somersault), a
// tumble (a tucked back somersault), giant circles on a high bar (at 2.8 m)
// and a swing on rings (straps from 5.8 m). Positions in metres, z up, the
// movement in the x-z plane, left = +y. Each landmark carries a plate whose
// pattern faces -y (the cameras' side) and turns with its segment.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "dltsync/synth/scene.h"

namespace dltsync {

constexpr int kNumLandmarks = 15;
extern const std::array<const char*, kNumLandmarks> kLandmarkNames;  // "l_wrist", ..., "head"

struct LandmarkPose {
  Eigen::Vector3d position;
  Eigen::Vector3d plate_x;  // the plate's right and up directions (unit); the
  Eigen::Vector3d plate_y;  // pattern faces plate_x x plate_y
};

// The body at true time t (s) of a movement lasting duration_s.
std::array<LandmarkPose, kNumLandmarks> BodyAt(SynthScene::Movement movement, double t, double duration_s);

}  // namespace dltsync
