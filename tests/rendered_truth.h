// Comparisons with a rendering's truth.json (dltsync render), shared by the
// end-to-end tests and the accuracy evaluation (bench/).
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace dltsync::testing {

// The RMS distance, object units, of points3d.csv's landmarks from the
// truth at the reference camera's frames; *n: the points compared
// (infinity when none).
inline double LandmarkRms(const nlohmann::json& truth, const std::filesystem::path& points3d, int* n) {
  std::map<long, const nlohmann::json*> by_time;
  for (const auto& s : truth["cameras"][0]["samples"])
    by_time[std::lround(s["time_s"].get<double>() * 1e6)] = &s["landmarks"];
  std::ifstream points(points3d);
  std::string line;
  std::getline(points, line);
  double sum_sq = 0.0;
  *n = 0;
  while (std::getline(points, line)) {
    std::stringstream ss(line);
    std::string t, m, x, y, z;
    std::getline(ss, t, ','), std::getline(ss, m, ','), std::getline(ss, x, ','), std::getline(ss, y, ',');
    std::getline(ss, z, ',');
    const auto it = by_time.find(std::lround(std::stod(t) * 1e6));
    if (it == by_time.end() || !it->second->contains(m)) continue;
    const auto& p = (*it->second)[m]["xyz"];
    const double dx = std::stod(x) - p[0].get<double>(), dy = std::stod(y) - p[1].get<double>(),
                 dz = std::stod(z) - p[2].get<double>();
    sum_sq += dx * dx + dy * dy + dz * dz;
    ++*n;
  }
  return *n > 0 ? std::sqrt(sum_sq / *n) : INFINITY;
}

}  // namespace dltsync::testing
