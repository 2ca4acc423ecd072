// Camera models from TOML files: Pose2Sim's Calib.toml (one table a camera,
// [cam_01], [cam_02], ..., each with size, matrix, distortions (k1, k2, p1,
// p2), rotation (a Rodrigues vector) and translation; tables without a
// matrix, such as [metadata], skipped) and caliscope's camera_array.toml
// ([cameras.0], [cameras.1], ..., the same keys, rotation as a 3x3 matrix
// and five distortions k1, k2, p1, p2, k3). Cameras in the order of their
// names (cam_01 before cam_02; caliscope's ids as numbers), which is the
// order they take on the command line. Read with toml11.
#pragma once

#include <string>
#include <vector>

#include "dltsync/core/opencv_camera.h"

namespace dltsync {

// False with a message naming the file, the camera and the key when the file
// is not TOML, holds no camera, or a camera lacks a key or has one of the
// wrong shape; fisheye cameras (Pose2Sim's `fisheye = true`) are refused.
bool ReadCameraToml(const std::string& path, std::vector<OpenCvCamera>* cameras, std::string* error);

}  // namespace dltsync
