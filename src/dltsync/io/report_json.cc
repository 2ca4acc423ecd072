#include "dltsync/io/report_json.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "dltsync/io/json_file.h"

namespace dltsync {
namespace {
// JSON has no NaN: a value that could not be computed is written as null.
nlohmann::json Number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
}  // namespace

nlohmann::json ReportJson(const SyncResult& r, const Provenance& provenance) {
  nlohmann::json j;
  const CameraSync& ref = r.cameras.at(r.reference);
  // The two-camera convenience keys describe the first non-reference camera.
  const CameraSync* second = nullptr;
  for (const auto& c : r.cameras)
    if (!c.is_reference) {
      second = &c;
      break;
    }
  j["reference"] = ref.name;
  if (second) {
    j["offset_s"] = Number(second->offset_s);
    j["ci95_s"] = {Number(second->ci95_s[0]), Number(second->ci95_s[1])};
    j["offset_frames"] = Number(second->offset_s / second->frame_period_s);
    j["rate"] = Number(second->rate);
    j["sigma"] = Number(second->sigma);
    j["k"] = Number(second->k);
  }
  j["global_rms_distance"] = Number(r.global_rms_distance);
  j["genlock"] = ToString(r.genlock);
  j["reason"] = r.reason;
  j["tolerance_s"] = r.tolerance_s;
  j["frames_used"] = r.frames_used;
  j["markers_used"] = r.markers_used;
  j["determined"] = r.determined;
  j["ambiguous"] = r.ambiguous;
  nlohmann::json candidates = nlohmann::json::array();
  if (second)
    for (const auto& c : second->candidates)
      candidates.push_back({{"offset_s", Number(c.offset_s)}, {"R", Number(c.global_rms_distance)}});
  j["candidates"] = candidates;
  nlohmann::json cams = nlohmann::json::array();
  for (const auto& c : r.cameras) {
    nlohmann::json cj = {{"name", c.name},
                         {"offset_s", Number(c.offset_s)},
                         {"rate", Number(c.rate)},
                         {"ci95_s", {Number(c.ci95_s[0]), Number(c.ci95_s[1])}},
                         {"offset_frames", Number(c.offset_s / c.frame_period_s)},
                         {"frame_period_s", Number(c.frame_period_s)},
                         {"sigma", Number(c.sigma)},
                         {"k", Number(c.k)},
                         {"note", c.note}};
    nlohmann::json cc = nlohmann::json::array();
    for (const auto& k : c.candidates)
      cc.push_back({{"offset_s", Number(k.offset_s)}, {"R", Number(k.global_rms_distance)}});
    cj["candidates"] = cc;
    nlohmann::json curve = nlohmann::json::array();
    for (const auto& [t, rr] : c.curve) curve.push_back({Number(t), Number(rr)});
    cj["curve"] = curve;
    cams.push_back(cj);
  }
  j["cameras"] = cams;
  nlohmann::json curve = nlohmann::json::array();
  if (second)
    for (const auto& [t, rr] : second->curve) curve.push_back({Number(t), Number(rr)});
  j["curve"] = curve;
  nlohmann::json options = nlohmann::json::object();
  for (const auto& [name, value] : provenance.options) options[name] = value;
  j["provenance"] = {{"version", DLTSYNC_VERSION},
                     {"command", provenance.command},
                     {"inputs", provenance.inputs},
                     {"options", options}};
  return j;
}

std::string FormatReportJson(const SyncResult& result, const Provenance& provenance) {
  return ReportJson(result, provenance).dump(1) + "\n";
}

namespace {
bool ReadReportMappingsUnchecked(const std::string& path, std::vector<ClockMapping>* mappings, int* reference,
                                 std::string* error) {
  mappings->clear();
  std::vector<std::string> names;
  nlohmann::json j;
  if (!ReadJsonFile(path, &j, error)) return false;
  if (!j.is_object() || !j.contains("cameras") || !j["cameras"].is_array()) {
    *error = path + ": expected a sync report with a \"cameras\" array";
    return false;
  }
  for (size_t i = 0; i < j["cameras"].size(); ++i) {
    const auto& c = j["cameras"][i];
    if (!c.is_object() || !c.contains("offset_s") || !c["offset_s"].is_number() ||
        (c.contains("rate") && !c["rate"].is_number())) {
      *error = path + ": cameras[" + std::to_string(i) + "]: expected numeric offset_s and rate";
      return false;
    }
    ClockMapping m;
    names.push_back(c.value("name", "cam" + std::to_string(i + 1)));
    m.offset_s = c["offset_s"].get<double>();
    m.rate = c.value("rate", 1.0);
    mappings->push_back(m);
  }
  const std::string reference_name = j.value("reference", std::string("cam1"));
  *reference = -1;
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == reference_name) *reference = static_cast<int>(i);
  if (*reference < 0) {
    *error = path + ": the reference camera '" + reference_name + "' is not among its cameras";
    return false;
  }
  return true;
}
}  // namespace

bool ReadReportMappings(const std::string& path, std::vector<ClockMapping>* mappings, int* reference,
                        std::string* error) {
  try {
    return ReadReportMappingsUnchecked(path, mappings, reference, error);
  } catch (const nlohmann::json::exception& e) {
    *error = path + ": a value has the wrong type (" + e.what() + ")";
    return false;
  }
}

}  // namespace dltsync
