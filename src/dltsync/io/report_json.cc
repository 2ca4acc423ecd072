#include "dltsync/io/report_json.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "dltsync/io/json_file.h"

namespace dltsync {
namespace {
// JSON has no NaN: a value that could not be computed is written as null.
nlohmann::json Number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

// The points of curve kept in the report: see StoredCurve in the header.
std::vector<std::pair<double, double>> Decimated(const std::vector<std::pair<double, double>>& curve,
                                                 const std::vector<double>& keep_around_s, double keep_half_width_s) {
  if (curve.size() <= kMaxStoredCurvePoints) return curve;
  const auto near = [&](double t) {
    for (double k : keep_around_s)
      if (std::abs(t - k) <= keep_half_width_s) return true;
    return false;
  };
  const size_t bins = kMaxStoredCurvePoints / 2;
  const double t0 = curve.front().first, span = curve.back().first - t0;
  std::vector<std::pair<double, double>> out;
  size_t i = 0;
  for (size_t b = 0; b < bins && i < curve.size(); ++b) {
    const double end = b + 1 == bins ? std::numeric_limits<double>::infinity() : t0 + span * (b + 1) / bins;
    size_t lo = curve.size(), hi = curve.size();
    for (; i < curve.size() && curve[i].first < end; ++i) {
      if (near(curve[i].first)) {
        out.push_back(curve[i]);
        continue;
      }
      if (std::isnan(curve[i].second)) continue;
      if (lo == curve.size() || curve[i].second < curve[lo].second) lo = i;
      if (hi == curve.size() || curve[i].second > curve[hi].second) hi = i;
    }
    for (size_t k : {std::min(lo, hi), std::max(lo, hi)})
      if (k < curve.size() && (out.empty() || out.back() != curve[k])) out.push_back(curve[k]);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

nlohmann::json CalibrationRefinementJson(const SyncResult& r) {
  const CalibrationRefinementReport& c = r.calibration;
  nlohmann::json j = {{"tried", c.tried}, {"used", c.used}, {"reason", c.reason}};
  if (!c.tried) return j;
  j["control_points"] = c.control_points;
  j["image_observations"] = c.image_observations;
  j["world_frame"] = c.prior_sigma_px > 0.0 ? "given DLTs" : "control points";
  j["survey_sigma"] = Number(c.survey_sigma);
  j["dlt_prior_px"] = Number(c.prior_sigma_px);
  j["pixel_sigma_px"] = Number(c.pixel_sigma_px);
  j["control_sigma_px"] = Number(c.control_sigma_px);
  j["detection_sigma_px"] = Number(c.detection_sigma_px);
  j["dlt_error_before"] = Number(c.dlt_error_before);
  j["dlt_error_after"] = Number(c.dlt_error_after);
  j["held_out_dlt_error_before"] = Number(c.held_out_before);
  j["held_out_dlt_error_after"] = Number(c.held_out_after);
  j["held_out_dlt_error_change_sd"] = Number(c.held_out_change_sd);
  j["moved_minimum"] = c.moved_minimum;
  return j;
}

// A camera's candidates, best first: each offset, R there and the rate it
// was found at.
nlohmann::json CandidatesJson(const CameraSync& camera) {
  nlohmann::json candidates = nlohmann::json::array();
  for (const OffsetCandidate& c : camera.candidates)
    candidates.push_back(
        {{"offset_s", Number(c.offset_s)}, {"R", Number(c.global_rms_distance)}, {"rate", Number(c.rate)}});
  return candidates;
}
}  // namespace

std::vector<std::pair<double, double>> StoredCurve(const CameraSync& camera) {
  std::vector<double> around;
  for (const OffsetCandidate& c : camera.candidates) around.push_back(c.offset_s);
  return Decimated(camera.curve, around, kStoredCurveKeepFrames * camera.frame_period_s);
}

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
  j["noise_rms_distance"] = Number(r.noise_rms_distance);
  j["residual_note"] = r.residual_note;
  j["genlock"] = ToString(r.genlock);
  j["reason"] = r.reason;
  j["tolerance_s"] = r.tolerance_s;
  j["frames_used"] = r.frames_used;
  j["markers_used"] = r.markers_used;
  j["determined"] = r.determined;
  j["ambiguous"] = r.ambiguous;
  j["candidates"] = second ? CandidatesJson(*second) : nlohmann::json::array();
  nlohmann::json cams = nlohmann::json::array();
  for (const auto& c : r.cameras) {
    nlohmann::json cj = {{"name", c.name},
                         {"offset_s", Number(c.offset_s)},
                         {"rate", Number(c.rate)},
                         {"line_time_s", Number(c.line_time_s)},
                         {"line_time_estimated", c.line_time_estimated},
                         {"line_time_ci95", {Number(c.line_time_ci95[0]), Number(c.line_time_ci95[1])}},
                         {"line_time_note", c.line_time_note},
                         {"ci95_s", {Number(c.ci95_s[0]), Number(c.ci95_s[1])}},
                         {"rate_ci95", {Number(c.rate_ci95[0]), Number(c.rate_ci95[1])}},
                         {"offset_frames", Number(c.offset_s / c.frame_period_s)},
                         {"frame_period_s", Number(c.frame_period_s)},
                         {"sigma", Number(c.sigma)},
                         {"k", Number(c.k)},
                         {"calibration_sigma_s", Number(c.calibration_sigma_s)},
                         {"calibration_rate_sigma", Number(c.calibration_rate_sigma)},
                         {"calibration_line_time_sigma_s", Number(c.calibration_line_time_sigma_s)},
                         {"clock_windows", c.clock_windows},
                         {"clock_windows_left_out", c.clock_windows_left_out},
                         {"clock_scatter", Number(c.clock_scatter)},
                         {"note", c.note}};
    cj["candidates"] = CandidatesJson(c);
    nlohmann::json curve = nlohmann::json::array();
    for (const auto& [t, rr] : StoredCurve(c)) curve.push_back({Number(t), Number(rr)});
    cj["curve"] = curve;
    cams.push_back(cj);
  }
  j["cameras"] = cams;
  nlohmann::json curve = nlohmann::json::array();
  if (second)
    for (const auto& [t, rr] : StoredCurve(*second)) curve.push_back({Number(t), Number(rr)});
  j["curve"] = curve;
  j["drift"] = r.drift;
  j["offset_moves"] = r.offset_moves;
  j["calibration_refinement"] = CalibrationRefinementJson(r);
  j["interval_includes"] = r.interval_includes_calibration ? nlohmann::json{"digitising noise", "calibration"}
                                                           : nlohmann::json{"digitising noise"};
  // Where the calibration's share came from (sync/calibration_interval.h).
  j["calibration_share_from"] = !r.interval_includes_calibration ? nlohmann::json()
                                : r.calibration.used             ? nlohmann::json("refinement covariance")
                                                                 : nlohmann::json("control points");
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
        (c.contains("rate") && !c["rate"].is_number()) ||
        (c.contains("line_time_s") && !c["line_time_s"].is_number())) {
      *error = path + ": cameras[" + std::to_string(i) + "]: expected numeric offset_s, rate and line_time_s";
      return false;
    }
    ClockMapping m;
    names.push_back(c.value("name", "cam" + std::to_string(i + 1)));
    m.offset_s = c["offset_s"].get<double>();
    m.rate = c.value("rate", 1.0);
    m.line_time_s = c.value("line_time_s", 0.0);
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
