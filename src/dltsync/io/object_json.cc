#include "dltsync/io/object_json.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "dltsync/io/json_file.h"

namespace dltsync {

bool ReadObjectJson(const std::string& path, CalibrationObject* object, std::string* error) {
  *object = CalibrationObject{};
  nlohmann::json j;
  if (!ReadJsonFile(path, &j, error)) return false;
  if (!j.is_object() || !j.contains("points") || !j["points"].is_array()) {
    *error = path + ": expected an object with a \"points\" array (docs/formats.md)";
    return false;
  }
  if (j.contains("name") && j["name"].is_string()) object->name = j["name"];
  if (j.contains("units") && j["units"].is_string()) object->units = j["units"];
  if (j.contains("family") && j["family"].is_string()) object->family = j["family"];
  std::set<std::string> seen;
  if (j["points"].empty()) {
    *error = path + ": \"points\" is empty; a calibration object needs at least 6 points of known position";
    return false;
  }
  for (size_t i = 0; i < j["points"].size(); ++i) {
    const auto& p = j["points"][i];
    const std::string where = path + ": points[" + std::to_string(i) + "]: ";
    if (!p.is_object() || !p.contains("name") || !p["name"].is_string() || !p.contains("xyz") || !p["xyz"].is_array() ||
        p["xyz"].size() != 3) {
      *error = where + "expected {\"name\": \"...\", \"xyz\": [x, y, z]}";
      return false;
    }
    CalibrationObject::Point point;
    point.name = p["name"];
    for (int k = 0; k < 3; ++k) {
      if (!p["xyz"][k].is_number() || !std::isfinite(p["xyz"][k].get<double>())) {
        *error = where + "xyz must hold 3 finite numbers";
        return false;
      }
      point.xyz(k) = p["xyz"][k].get<double>();
    }
    if (!seen.insert(point.name).second) {
      *error = where + "duplicate point name '" + point.name + "'";
      return false;
    }
    object->points.push_back(point);
  }
  return true;
}

}  // namespace dltsync
