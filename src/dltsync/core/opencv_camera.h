// A camera in OpenCV's pinhole model with its distortion, as Pose2Sim's
// Calib.toml and caliscope's camera_array.toml hold it (io/camera_toml.h):
//   x_cam = R x_world + t,  x' = x_cam / z_cam,  y' = y_cam / z_cam,  r^2 = x'^2 + y'^2
//   x'' = x' (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x' y' + p2 (r^2 + 2 x'^2)
//   y'' = y' (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y'^2) + 2 p2 x' y'
//   u = fx x'' + cx,  v = fy y'' + cy
// (OpenCV's calib3d documentation), in pixels with (0, 0) the centre of the
// top-left pixel, as dltsync's own convention. x_world in the calibration's
// units (metres for both tools).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

namespace dltsync {

struct OpenCvCamera {
  std::string name;
  int width_px = 0, height_px = 0;
  Eigen::Matrix3d camera_matrix = Eigen::Matrix3d::Identity();  // K: fx, fy, cx, cy (and skew)
  std::array<double, 5> distortion{};                           // k1, k2, p1, p2, k3 (OpenCV's order)
  Eigen::Matrix3d cam_from_world_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d cam_from_world_translation = Eigen::Vector3d::Zero();

  bool has_distortion() const {
    for (double d : distortion)
      if (d != 0.0) return true;
    return false;
  }

  // The distorted normalised position (x'', y'') of the ideal one (x', y').
  Eigen::Vector2d Distort(const Eigen::Vector2d& ideal) const {
    const double x = ideal.x(), y = ideal.y(), r2 = x * x + y * y;
    const auto& [k1, k2, p1, p2, k3] = distortion;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
            y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
  }

  // Pixel position of a normalised image position (K applied).
  Eigen::Vector2d ToPixels(const Eigen::Vector2d& normalised) const {
    const Eigen::Vector3d p = camera_matrix * Eigen::Vector3d(normalised.x(), normalised.y(), 1.0);
    return p.head<2>() / p.z();
  }

  // Where the camera sees point_in_world (in front of it), px.
  Eigen::Vector2d Project(const Eigen::Vector3d& point_in_world) const {
    const Eigen::Vector3d c = cam_from_world_rotation * point_in_world + cam_from_world_translation;
    return ToPixels(Distort(c.head<2>() / c.z()));
  }
};

}  // namespace dltsync
