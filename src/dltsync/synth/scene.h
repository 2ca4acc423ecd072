// A synthetic scene: cameras, a calibration object of AprilTag plates, and a
// moving body of 15 landmarks carrying AprilTag plates; read from the scene
// JSON (sample_videos/README.md documents every key and its default).
//
// Camera model: pinhole with principal point (cx, cy) in the interface's
// pixel convention ((0,0) the centre of the top-left pixel) and radial
// distortion on normalised coordinates, x_d = x (1 + k1 r^2 + k2 r^4) (Brown;
// OpenCV's k1, k2). Clocks: frame k is stamped t = k / fps and its exposure
// is centred on the true instant (1 + rate_ppm 1e-6) t + offset_s; fields of
// interlaced video are stamped half a frame apart; with a rolling shutter,
// row r is exposed line_time_s * r (camera clock) after that instant, the
// time model of core/rolling_shutter.h.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dltsync/core/dlt_types.h"

namespace dltsync {

struct SynthCamera {
  std::string name;
  int width = 1280, height = 720;
  double focal_px = 1400.0;
  Eigen::Vector2d principal_point{639.5, 359.5};
  double k1 = 0.0, k2 = 0.0;
  Eigen::Vector3d position{0, -8, 1.5};
  Eigen::Vector3d look_at{0, 0, 1.5};
  int fps_num = 50, fps_den = 1;  // frame rate fps_num / fps_den
  double offset_s = 0.0;
  double rate_ppm = 0.0;
  double exposure_s = 0.0;  // 0: an instantaneous shutter (no motion blur)
  enum class Scan { kProgressive, kTopFieldFirst, kBottomFieldFirst };
  Scan scan = Scan::kProgressive;
  double line_time_s = 0.0;  // rolling shutter; 0: global shutter
  double noise_sigma = 1.0;  // sensor noise, grey levels (of 255)
  enum class Codec { kH264, kFfv1 };
  Codec codec = Codec::kH264;
  int crf = 18;

  double fps() const { return static_cast<double>(fps_num) / fps_den; }
  double rate() const { return 1.0 + rate_ppm * 1e-6; }
  // The reference-clock instant of camera time t.
  double TrueTime(double t_cam) const { return rate() * t_cam + offset_s; }
  Eigen::Matrix3d CamFromWorldRotation() const;
  // The true DLT (distortion aside), interface pixel convention.
  Dlt TrueDlt() const;
  // Image position of a world point, distortion included; false if it is
  // behind the camera.
  bool Project(const Eigen::Vector3d& point_in_world, Eigen::Vector2d* uv_px) const;
  // Undistorted normalised coordinates (x, y) of a pixel position (Newton).
  Eigen::Vector2d Undistort(const Eigen::Vector2d& uv_px) const;
};

struct ObjectTag {
  std::string name;  // "tag<ID>"
  int id = 0;
  Eigen::Vector3d centre;
  Eigen::Vector3d normal{0, -1, 0};  // the side the pattern is printed on
};

struct SynthScene {
  std::uint32_t seed = 1;
  double duration_s = 3.0;
  std::string family = "tag36h11";
  enum class Movement { kVault, kTumble, kGiantCircle, kRings };
  Movement movement = Movement::kGiantCircle;
  double body_tag_size_m = 0.14;  // black-border edge, AprilTag's "tag size"
  int body_first_id = 100;        // landmark i carries tag body_first_id + i
  // What each landmark carries: an AprilTag plate, or a bright sphere (a
  // retro-reflective marker under a ring light) for blob detection.
  enum class BodyMarkers { kTags, kSpheres };
  BodyMarkers body_markers = BodyMarkers::kTags;
  double sphere_radius_m = 0.03;
  double object_tag_size_m = 0.2;
  double object_visible_until_s = -1.0;  // < 0: visible throughout
  std::vector<ObjectTag> object;
  std::string object_name = "frame";
  enum class Background { kPlain, kTextured, kCluttered };
  Background background = Background::kTextured;
  double lighting_variation = 0.05;  // relative amplitude of a slow gain change
  int supersampling = 4;             // samples per pixel per axis
  int blur_samples = 5;              // instants per exposure (when exposure_s > 0)
  std::vector<SynthCamera> cameras;
};

// The marker name of landmark i in the truth and the digitised data:
// "tag<body_first_id + i>" for plates, the landmark's name (kLandmarkNames,
// "l_wrist", ...) for spheres.
std::string LandmarkMarkerName(const SynthScene& scene, int i);

// Parses a scene; errors name the key and what was expected.
bool SceneFromJson(const nlohmann::json& json, SynthScene* scene, std::string* error);

// The object file of interface.md for the scene's calibration object.
nlohmann::json ObjectJson(const SynthScene& scene);

const char* ToString(SynthScene::Movement movement);

}  // namespace dltsync
