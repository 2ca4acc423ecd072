#include "dltsync/io/html_report.h"

#include <cmath>
#include <nlohmann/json.hpp>

// Compiled in by report_page/embed.cmake, each as null-terminated pieces:
// the page, its style and script (report_page/), Debian's three.js and
// Chart.js.
extern const char* const dltsync_report_page_html[];
extern const char* const dltsync_report_page_css[];
extern const char* const dltsync_report_page_js[];
extern const char* const dltsync_report_page_three[];
extern const char* const dltsync_report_page_chart[];

namespace dltsync {
namespace {

nlohmann::json CalibrationJson(const std::vector<CameraCalibrationReport>& cameras) {
  nlohmann::json calibration = nlohmann::json::array();
  for (const CameraCalibrationReport& c : cameras) {
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& [name, error_px] : c.point_errors) pts.push_back({{"name", name}, {"error_px", error_px}});
    nlohmann::json models = nlohmann::json::array();
    for (const auto& m : c.models)
      models.push_back({{"parameters", m.parameters},
                        {"rms_reprojection_px", m.rms_reprojection_px},
                        {"rms_held_out_px", m.rms_held_out_px}});
    calibration.push_back({{"camera", c.camera},
                           {"parameters", c.parameters},
                           {"recommended", c.recommended},
                           {"models", models},
                           {"points", pts}});
  }
  return calibration;
}

// A number as the page needs it: to `decimals` places (the page draws, it
// does not measure: report.json and points3d.csv hold the full values),
// null where it is not finite.
nlohmann::json Rounded(double v, int decimals) {
  if (!std::isfinite(v)) return nullptr;
  const double scale = std::pow(10.0, decimals);
  return std::round(v * scale) / scale;
}

nlohmann::json Triple(const std::array<double, 3>& v, int decimals) {
  return {Rounded(v[0], decimals), Rounded(v[1], decimals), Rounded(v[2], decimals)};
}

nlohmann::json GeometryJson(const RunReport& r) {
  nlohmann::json placements = nlohmann::json::array(), object_points = nlohmann::json::array();
  for (const CameraPlacement& p : r.placements)
    placements.push_back({{"camera", p.camera}, {"centre", Triple(p.centre, 5)}, {"axis", Triple(p.axis, 5)}});
  for (const ObjectPointReport& p : r.object_points)
    object_points.push_back({{"name", p.name}, {"xyz", Triple(p.xyz, 5)}});
  nlohmann::json segments = nlohmann::json::array();
  for (const auto& [a, b] : r.segments) segments.push_back({a, b});
  return {{"cameras", placements}, {"object_points", object_points}, {"segments", segments}};
}

nlohmann::json PageData(const RunReport& r) {
  nlohmann::json data = {{"report", ReportJson(r.sync, r.provenance)}, {"units", r.units}};
  data["calibration"] = CalibrationJson(r.calibration);
  nlohmann::json markers = nlohmann::json::array();
  for (const MarkerReport& m : r.markers)
    markers.push_back(
        {{"marker", m.marker}, {"label", m.label}, {"points", m.points}, {"rms_distance", m.rms_distance}});
  data["markers"] = markers;
  data["geometry"] = GeometryJson(r);
  nlohmann::json trajectories = nlohmann::json::object();
  for (const auto& [marker, samples] : r.trajectories)
    for (const auto& s : samples)
      trajectories[marker].push_back(
          {Rounded(s[0], 5), Rounded(s[1], 5), Rounded(s[2], 5), Rounded(s[3], 5), Rounded(s[4], 6)});
  data["trajectories"] = trajectories;
  return data;
}

// Text inside <script> or <style> ends at "</": escaped where it could
// appear (a JSON string; the libraries hold none, checked here all the same).
std::string Inlined(std::string text, const std::string& closing, const std::string& escaped) {
  for (size_t at = text.find(closing); at != std::string::npos; at = text.find(closing, at + escaped.size()))
    text.replace(at, closing.size(), escaped);
  return text;
}

std::string Joined(const char* const* pieces) {
  std::string text;
  for (; *pieces != nullptr; ++pieces) text += *pieces;
  return text;
}

}  // namespace

std::string FormatHtmlReport(const RunReport& report) {
  const std::pair<const char*, std::string> parts[] = {
      {"@STYLE@", Joined(dltsync_report_page_css)},
      {"@THREE@", Inlined(Joined(dltsync_report_page_three), "</script", "<\\/script")},
      {"@CHART@", Inlined(Joined(dltsync_report_page_chart), "</script", "<\\/script")},
      {"@DATA@", Inlined(PageData(report).dump(), "</", "<\\/")},
      {"@SCRIPT@", Joined(dltsync_report_page_js)},
  };
  // Each placeholder replaced once, in the page's order, so that no part's
  // text is searched for the next placeholder.
  const std::string page = Joined(dltsync_report_page_html);
  std::string out;
  size_t from = 0;
  for (const auto& [placeholder, text] : parts) {
    const size_t at = page.find(placeholder, from);
    out.append(page, from, at - from).append(text);
    from = at + std::string(placeholder).size();
  }
  return out.append(page, from, std::string::npos);
}

}  // namespace dltsync
