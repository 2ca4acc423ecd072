#include "dltsync/io/camera_toml.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <toml.hpp>

namespace dltsync {
namespace {

// A TOML number (integers too: caliscope writes size = [1280, 720]).
bool Number(const toml::value& v, double* x) {
  if (v.is_floating())
    *x = v.as_floating();
  else if (v.is_integer())
    *x = static_cast<double>(v.as_integer());
  else
    return false;
  return true;
}

bool Numbers(const toml::value& v, size_t n, double* out) {
  if (!v.is_array() || v.as_array().size() != n) return false;
  for (size_t i = 0; i < n; ++i)
    if (!Number(v.as_array()[i], &out[i])) return false;
  return true;
}

// What one camera's table holds; *what names the key at fault.
bool ReadCamera(const toml::table& t, OpenCvCamera* c, std::string* what) {
  const auto key = [&](const char* k) -> const toml::value* {
    *what = k;
    const auto at = t.find(k);
    return at == t.end() ? nullptr : &at->second;
  };
  double size[2];
  const toml::value* v = key("size");
  if (!v || !Numbers(*v, 2, size)) return false;
  c->width_px = static_cast<int>(size[0]);
  c->height_px = static_cast<int>(size[1]);
  v = key("matrix");
  if (!v || !v->is_array() || v->as_array().size() != 3) return false;
  for (int r = 0; r < 3; ++r) {
    double row[3];
    if (!Numbers(v->as_array()[r], 3, row)) return false;
    for (int k = 0; k < 3; ++k) c->camera_matrix(r, k) = row[k];
  }
  v = key("distortions");
  c->distortion.fill(0.0);
  if (!v || !(Numbers(*v, 4, c->distortion.data()) || Numbers(*v, 5, c->distortion.data()))) return false;
  v = key("translation");
  if (!v || !Numbers(*v, 3, c->cam_from_world_translation.data())) return false;
  v = key("rotation");
  double rodrigues[3];
  if (v && Numbers(*v, 3, rodrigues)) {
    const Eigen::Vector3d axis(rodrigues[0], rodrigues[1], rodrigues[2]);
    c->cam_from_world_rotation = axis.norm() > 0 ? Eigen::AngleAxisd(axis.norm(), axis.normalized()).toRotationMatrix()
                                                 : Eigen::Matrix3d::Identity();
  } else if (v && v->is_array() && v->as_array().size() == 3) {
    for (int r = 0; r < 3; ++r) {
      double row[3];
      if (!Numbers(v->as_array()[r], 3, row)) return false;
      for (int k = 0; k < 3; ++k) c->cam_from_world_rotation(r, k) = row[k];
    }
  } else {
    return false;
  }
  const auto fisheye = t.find("fisheye");
  if (fisheye != t.end() && fisheye->second.is_boolean() && fisheye->second.as_boolean()) {
    *what = "fisheye: the fisheye model is not supported (its distortion is not the DLT's)";
    return false;
  }
  return true;
}

// Names in order: cam_2 before cam_10, caliscope's "0".."9" as numbers.
bool NameBefore(const std::string& a, const std::string& b) {
  const auto digits = [](const std::string& s) {
    size_t i = s.size();
    while (i > 0 && std::isdigit(static_cast<unsigned char>(s[i - 1]))) --i;
    return i;
  };
  const size_t da = digits(a), db = digits(b);
  if (a.compare(0, da, b, 0, db) != 0 || da == a.size() || db == b.size()) return a < b;
  return std::strtoll(a.c_str() + da, nullptr, 10) < std::strtoll(b.c_str() + db, nullptr, 10);
}

}  // namespace

bool ReadCameraToml(const std::string& path, std::vector<OpenCvCamera>* cameras, std::string* error) {
  cameras->clear();
  toml::value data;
  try {
    data = toml::parse(path);
  } catch (const std::exception& e) {
    // toml11's messages run over several lines with an excerpt: keep the first.
    const std::string what = e.what();
    *error = path + ": not a TOML file that can be read (" + what.substr(0, what.find('\n')) + ")";
    return false;
  }
  if (!data.is_table()) {
    *error = path + ": expected TOML tables of cameras";
    return false;
  }
  // caliscope nests its cameras under [cameras]; Pose2Sim puts them at the top.
  const toml::table* top = &data.as_table();
  const auto nested = top->find("cameras");
  if (nested != top->end() && nested->second.is_table()) top = &nested->second.as_table();
  std::vector<std::string> names;
  for (const auto& [name, value] : *top)
    if (value.is_table() && value.as_table().count("matrix")) names.push_back(name);
  std::sort(names.begin(), names.end(), NameBefore);
  for (const std::string& name : names) {
    OpenCvCamera camera;
    camera.name = name;
    std::string what;
    if (!ReadCamera(top->at(name).as_table(), &camera, &what)) {
      *error = path + ": camera " + name + ": " +
               (what.find(':') != std::string::npos ? what : "missing or malformed '" + what + "'");
      return false;
    }
    cameras->push_back(camera);
  }
  if (cameras->empty()) {
    *error = path + ": no camera (a table with a 'matrix', as Pose2Sim's Calib.toml or caliscope's camera_array.toml)";
    return false;
  }
  return true;
}

}  // namespace dltsync
