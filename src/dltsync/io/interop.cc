#include "dltsync/io/interop.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <regex>

#include "dltsync/io/json_file.h"
#include "dltsync/io/text_table.h"

namespace dltsync {

PixelConvention ConventionOf(XyptsConvention tool, double height_px) {
  switch (tool) {
    case XyptsConvention::kDltdv7:
      return {1.0, -1.0, height_px};
    case XyptsConvention::kDltdv8:
      return {1.0, 1.0, 1.0};
    case XyptsConvention::kArgus:
      return {0.0, -1.0, height_px};
  }
  return {};
}

bool NeedsHeight(XyptsConvention tool) { return tool != XyptsConvention::kDltdv8; }

namespace {
// Camera c's image height (0-based c): one for all, one per camera, or none.
double HeightOf(const std::vector<double>& heights, size_t c) {
  return heights.empty() ? 0.0 : heights.size() == 1 ? heights[0] : heights[c];
}
}  // namespace

bool ParseXyptsConvention(const std::string& name, XyptsConvention* tool) {
  static const std::map<std::string, XyptsConvention> kNames = {
      {"dltdv7", XyptsConvention::kDltdv7}, {"dltdv8", XyptsConvention::kDltdv8}, {"argus", XyptsConvention::kArgus}};
  const auto it = kNames.find(name);
  if (it == kNames.end()) return false;
  *tool = it->second;
  return true;
}

// x = u + a and y = s v + b, written into the DLT's numerators: with N_u,
// N_v our numerators and W the common denominator, x W = N_u + a W and
// y W = s N_v + b W. The distortion centre follows from L1..L11, and a flip
// (s = -1) turns eta into -eta, so of the distortion terms only L16 (Brown's
// second decentering term) changes sign.
Dlt DltToPixelConvention(const Dlt& d, const PixelConvention& c) {
  Dlt o = d;
  if (c.y_sign < 0) o.D[4] = -d.D[4];
  const auto& L = d.L;
  for (int k = 0; k < 3; ++k) {
    o.L[k] = L[k] + c.x_shift * L[8 + k];
    o.L[4 + k] = c.y_sign * L[4 + k] + c.y_origin * L[8 + k];
  }
  o.L[3] = L[3] + c.x_shift;
  o.L[7] = c.y_sign * L[7] + c.y_origin;
  return o;
}

// The inverse map u = x - a, v = s (y - b) (s = +-1 is its own inverse).
Dlt DltFromPixelConvention(const Dlt& d, const PixelConvention& c) {
  return DltToPixelConvention(d, {-c.x_shift, c.y_sign, -c.y_sign * c.y_origin});
}

Dlt DltToDltdv(const Dlt& d, double h) { return DltToPixelConvention(d, ConventionOf(XyptsConvention::kDltdv7, h)); }
Dlt DltFromDltdv(const Dlt& d, double h) {
  return DltFromPixelConvention(d, ConventionOf(XyptsConvention::kDltdv7, h));
}

bool ReadXyptsCsv(const std::string& path, XyptsConvention tool, const std::vector<double>& heights, double fps,
                  std::vector<std::vector<DigitisedRow>>* rows, std::string* error) {
  rows->clear();
  std::vector<TextRow> table;
  if (!ReadTextTable(path, &table, error)) return false;
  if (table.empty()) {
    *error = path + ": empty file; expected a DLTdv/Argus xypts header (<track>_cam<N>_X,...)";
    return false;
  }
  if (!(fps > 0.0)) {
    *error = path + ": xypts files carry no times: give the frame rate";
    return false;
  }
  // DLTdv's pt1_cam1_X, Argus's pt1_cam_1_x.
  const std::regex column(R"((.+)_cam_?([0-9]+)_([XYxy]))");
  struct Column {
    std::string track;
    int camera;
    bool is_x;
  };
  std::vector<Column> columns;
  int cameras = 0;
  for (const std::string& h : table.front().fields) {
    std::smatch m;
    std::string name = h;
    name.erase(std::remove(name.begin(), name.end(), '"'), name.end());
    if (!std::regex_match(name, m, column)) {
      *error = path + ":1: column '" + h + "' is not <track>_cam<N>_X or _Y (DLTdv), <track>_cam_<N>_x or _y (Argus)";
      return false;
    }
    // Cameras are numbered from 1 (DLTdv/Argus), and there are not thousands.
    constexpr int kMaxCameras = 1000;
    const std::string number = m[2];
    int camera = 0;
    const auto [end, ec] = std::from_chars(number.data(), number.data() + number.size(), camera);
    if (ec != std::errc() || end != number.data() + number.size() || camera < 1 || camera > kMaxCameras) {
      *error = path + ":1: column '" + h + "': cameras are numbered 1 to " + std::to_string(kMaxCameras);
      return false;
    }
    columns.push_back({m[1], camera, m[3] == "X" || m[3] == "x"});
    cameras = std::max(cameras, columns.back().camera);
  }
  if (NeedsHeight(tool) && (heights.empty() || (heights.size() != 1 && static_cast<int>(heights.size()) != cameras))) {
    *error = path + ": y is measured up from the bottom in this convention: give one image height for every camera, " +
             "or one for all (" + std::to_string(cameras) + " cameras)";
    return false;
  }
  rows->assign(cameras, {});
  for (size_t r = 1; r < table.size(); ++r) {
    const auto& f = table[r].fields;
    if (f.size() != columns.size()) {
      *error = path + ":" + std::to_string(table[r].line) + ": expected " + std::to_string(columns.size()) + " fields";
      return false;
    }
    const int frame = static_cast<int>(r - 1);
    std::map<std::pair<int, std::string>, std::pair<double, double>> xy;
    for (size_t k = 0; k < columns.size(); ++k) {
      if (f[k] == "NaN" || f[k] == "nan" || f[k].empty()) continue;
      double value;
      if (!ParseFiniteDouble(f[k], &value)) {
        *error = path + ":" + std::to_string(table[r].line) + ": '" + f[k] + "' is not a number or NaN";
        return false;
      }
      auto& p = xy.try_emplace({columns[k].camera, columns[k].track}, NAN, NAN).first->second;
      (columns[k].is_x ? p.first : p.second) = value;
    }
    for (const auto& [key, p] : xy) {
      if (std::isnan(p.first) || std::isnan(p.second)) continue;
      const PixelConvention c = ConventionOf(tool, HeightOf(heights, key.first - 1));
      (*rows)[key.first - 1].push_back(
          {frame, frame / fps, key.second, p.first - c.x_shift, c.y_sign * (p.second - c.y_origin)});
    }
  }
  return true;
}

const std::vector<std::string>& Body25Names() {
  static const std::vector<std::string> names = {
      "Nose", "Neck",    "RShoulder", "RElbow", "RWrist",  "LShoulder", "LElbow", "LWrist", "MidHip",
      "RHip", "RKnee",   "RAnkle",    "LHip",   "LKnee",   "LAnkle",    "REye",   "LEye",   "REar",
      "LEar", "LBigToe", "LSmallToe", "LHeel",  "RBigToe", "RSmallToe", "RHeel"};
  return names;
}

const std::vector<std::string>& Body25bNames() {
  static const std::vector<std::string> names = {
      "Nose",   "LEye",    "REye",      "LEar",  "REar",    "LShoulder", "RShoulder", "LElbow", "RElbow",
      "LWrist", "RWrist",  "LHip",      "RHip",  "LKnee",   "RKnee",     "LAnkle",    "RAnkle", "Neck",
      "Head",   "LBigToe", "LSmallToe", "LHeel", "RBigToe", "RSmallToe", "RHeel"};
  return names;
}

bool ReadOpenPoseDirectory(const std::string& dir, double fps, double min_confidence,
                           const std::vector<std::string>& keypoint_names, std::vector<DigitisedRow>* rows,
                           std::string* error) {
  rows->clear();
  if (!(fps > 0.0)) {
    *error = dir + ": OpenPose files carry no times: give the frame rate";
    return false;
  }
  const auto& names = keypoint_names.empty() ? Body25Names() : keypoint_names;
  std::error_code ec;
  std::vector<std::pair<int, std::string>> files;
  // OpenPose writes <name>_<frame>_keypoints.json; Pose2Sim's tools <name>.<frame>.json.
  const std::regex pattern(R"(.*?([0-9]+)(_keypoints)?\.json)");
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    int frame = 0;
    if (!std::regex_match(name, m, pattern)) continue;
    if (!ParseInt(m[1], &frame)) {
      *error = entry.path().string() + ": the frame number in the name is out of range";
      return false;
    }
    files.emplace_back(frame, entry.path().string());
  }
  if (ec) {
    *error = dir + ": cannot read the directory (" + ec.message() + ")";
    return false;
  }
  if (files.empty()) {
    *error = dir + ": no *_<frame>_keypoints.json (or *.<frame>.json) files";
    return false;
  }
  std::sort(files.begin(), files.end());
  const int first = files.front().first;
  for (const auto& [number, path] : files) {
    nlohmann::json j;
    if (!ReadJsonFile(path, &j, error)) return false;
    if (!j.contains("people") || !j["people"].is_array()) {
      *error = path + ": expected {\"people\": [...]}";
      return false;
    }
    const nlohmann::json* best = nullptr;
    double best_score = -1.0;
    for (const auto& person : j["people"]) {
      if (!person.contains("pose_keypoints_2d") || !person["pose_keypoints_2d"].is_array()) continue;
      double score = 0.0;
      const auto& k = person["pose_keypoints_2d"];
      for (size_t i = 2; i < k.size(); i += 3) score += k[i].is_number() ? k[i].get<double>() : 0.0;
      if (score > best_score) best_score = score, best = &k;
    }
    if (best == nullptr) continue;
    const int frame = number - first;
    for (size_t i = 0; i + 2 < best->size(); i += 3) {
      const auto& x = (*best)[i];
      const auto& y = (*best)[i + 1];
      const auto& c = (*best)[i + 2];
      if (!x.is_number() || !y.is_number() || !c.is_number() || c.get<double>() < min_confidence ||
          !(c.get<double>() > 0.0))
        continue;
      const size_t index = i / 3;
      // The confidence is the row's weight (RTMPose's may exceed 1: kept at 1).
      rows->push_back({frame, frame / fps, index < names.size() ? names[index] : "kp" + std::to_string(index),
                       x.get<double>(), y.get<double>(), std::min(1.0, c.get<double>())});
    }
  }
  if (rows->empty()) {
    *error = dir + ": no keypoint above confidence " + std::to_string(min_confidence);
    return false;
  }
  return true;
}

}  // namespace dltsync

namespace dltsync {

std::string FormatXyptsCsv(const std::vector<std::vector<DigitisedRow>>& cameras, XyptsConvention tool,
                           const std::vector<double>& heights) {
  std::map<std::string, int> point_of;  // marker -> column block, by name
  int frames = 0;
  for (const auto& rows : cameras)
    for (const DigitisedRow& r : rows) {
      point_of.emplace(r.marker, 0);
      frames = std::max(frames, r.frame + 1);
    }
  int next = 0;
  for (auto& [marker, index] : point_of) index = next++;
  const size_t nc = cameras.size();
  std::vector<double> table(static_cast<size_t>(frames) * point_of.size() * nc * 2, NAN);
  for (size_t c = 0; c < nc; ++c) {
    const PixelConvention pc = ConventionOf(tool, HeightOf(heights, c));
    for (const DigitisedRow& r : cameras[c]) {
      const size_t at = (static_cast<size_t>(r.frame) * point_of.size() + point_of[r.marker]) * nc * 2 + c * 2;
      table[at] = r.u_px + pc.x_shift;
      table[at + 1] = pc.y_sign * r.v_px + pc.y_origin;
    }
  }
  std::string out;
  const bool argus = tool == XyptsConvention::kArgus;
  for (const auto& [marker, index] : point_of)
    for (size_t c = 0; c < nc; ++c)
      for (const char* axis : argus ? std::array{"x", "y"} : std::array{"X", "Y"})
        out += (out.empty() ? "" : ",") + marker + (argus ? "_cam_" : "_cam") + std::to_string(c + 1) + "_" + axis;
  out += "\n";
  char value[32];
  const size_t per_row = point_of.size() * nc * 2;
  for (int f = 0; f < frames; ++f) {
    for (size_t k = 0; k < per_row; ++k) {
      const double v = table[f * per_row + k];
      if (std::isnan(v))
        std::snprintf(value, sizeof value, "%sNaN", k ? "," : "");
      else
        std::snprintf(value, sizeof value, "%s%.4f", k ? "," : "", v);
      out += value;
    }
    out += "\n";
  }
  return out;
}

}  // namespace dltsync
