// The calibration object file (interface.md):
//   {"name": "...", "units": "m", "points": [{"name": "tag0", "xyz": [x, y, z]}, ...]}
// Extra keys are ignored. Point names must be unique.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace dltsync {

struct CalibrationObject {
  std::string name;
  std::string units = "m";
  std::string family = "tag36h11";
  struct Point {
    std::string name;
    Eigen::Vector3d xyz;
  };
  std::vector<Point> points;
};

bool ReadObjectJson(const std::string& path, CalibrationObject* object, std::string* error);

}  // namespace dltsync
