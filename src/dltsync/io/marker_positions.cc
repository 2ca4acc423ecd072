#include "dltsync/io/marker_positions.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "dltsync/io/json_file.h"

namespace dltsync {

bool ReadMarkerPositions(const std::string& path, std::vector<MarkerPosition>* markers, std::string* error) {
  markers->clear();
  nlohmann::json j;
  if (!ReadJsonFile(path, &j, error)) return false;
  const auto fail = [&](const std::string& what) {
    *error = path + ": " + what;
    markers->clear();
    return false;
  };
  if (!j.is_object() || !j.contains("markers") || !j["markers"].is_array() || j["markers"].empty())
    return fail("expected {\"markers\": [{\"name\": \"l_wrist\", \"uv\": [u, v]}, ...]} with at least one marker");
  std::set<std::string> names;
  for (size_t i = 0; i < j["markers"].size(); ++i) {
    const nlohmann::json& m = j["markers"][i];
    const std::string at = "markers[" + std::to_string(i) + "]";
    if (!m.is_object() || !m.contains("name") || !m["name"].is_string() || m["name"].get<std::string>().empty())
      return fail(at + ": expected a non-empty \"name\"");
    const std::string name = m["name"].get<std::string>();
    if (name.find_first_of(",\"\n\r") != std::string::npos)
      return fail(at + ": the name may not hold , \" or a newline");
    if (!names.insert(name).second) return fail(at + ": the name " + name + " is given twice");
    if (!m.contains("uv") || !m["uv"].is_array() || m["uv"].size() != 2 || !m["uv"][0].is_number() ||
        !m["uv"][1].is_number())
      return fail(at + " (" + name + "): expected \"uv\": [u, v], two numbers");
    const Eigen::Vector2d uv(m["uv"][0].get<double>(), m["uv"][1].get<double>());
    if (!uv.allFinite()) return fail(at + " (" + name + "): u and v must be finite");
    markers->emplace_back(name, uv);
  }
  return true;
}

}  // namespace dltsync
