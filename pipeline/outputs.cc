#include "pipeline/outputs.h"

#include <cmath>
#include <filesystem>
#include <functional>
#include <vector>

#include "dltsync/io/atomic_file.h"
#include "dltsync/io/c3d.h"
#include "dltsync/io/dlt_csv.h"
#include "dltsync/io/html_report.h"
#include "dltsync/io/interrupt_cleanup.h"
#include "dltsync/io/points_csv.h"

namespace dltsync {
namespace {

namespace fs = std::filesystem;

// The files of one run's directory, each whole or not at all; on failure
// (or interrupt) the ones written go, and the directory if it was made here.
class RunDirectory {
 public:
  bool Open(const std::string& dir, std::string* error) {
    dir_ = dir;
    created_ = !fs::exists(dir_);
    std::error_code ec;
    fs::create_directories(dir_, ec);
    if (ec) {
      *error = dir + ": cannot create (" + ec.message() + ")";
      return false;
    }
    if (created_) unfinished_.Add(dir_.string(), true);
    return true;
  }
  using Fill = std::function<bool(const TextSink& sink, std::string* error)>;
  bool Write(const std::string& name, const Fill& fill, std::string* error) {
    AtomicFileWriter file;
    const TextSink sink = [&file](const std::string& piece, std::string* e) { return file.Write(piece, e); };
    if (!file.Open((dir_ / name).string(), error) || !fill(sink, error) || !file.Commit(error)) return GiveUp(error);
    written_.push_back(dir_ / name);
    unfinished_.Add((dir_ / name).string());
    return true;
  }
  bool WriteText(const std::string& name, const std::string& text, std::string* error) {
    return Write(
        name, [&](const TextSink& sink, std::string* e) { return sink(text, e); }, error);
  }
  bool GiveUp(std::string* error) {
    std::error_code ec;
    for (const auto& p : written_) fs::remove(p, ec);
    if (created_) fs::remove_all(dir_, ec);
    *error += "; removed what this run wrote";
    return false;
  }
  void Keep() { unfinished_.Release(); }

 private:
  fs::path dir_;
  bool created_ = false;
  std::vector<fs::path> written_;
  InterruptGuard unfinished_;
};

nlohmann::json CalibrationData(const RunState& s) {
  nlohmann::json calibration = nlohmann::json::array();
  for (size_t c = 0; c < s.calibration.per_camera.size(); ++c) {
    nlohmann::json pts = nlohmann::json::array();
    for (size_t i = 0; i < s.calibration.observations[c].size(); ++i)
      pts.push_back({{"name", s.calibration.observations[c][i].name},
                     {"error_px", s.calibration.per_camera[c].reprojection_error_px[i]}});
    nlohmann::json models = nlohmann::json::array();
    for (const DltModelAssessment& m : s.calibration.models[c])
      if (m.calibration.ok())
        models.push_back({{"parameters", m.parameters},
                          {"rms_reprojection_px", m.calibration.rms_reprojection_px},
                          {"rms_held_out_px", m.rms_held_out_px}});
    calibration.push_back({{"camera", s.cameras.Extent(c).name},
                           {"parameters", s.calibration.dlts[c].parameter_count()},
                           {"recommended", s.calibration.recommended[c]},
                           {"models", models},
                           {"points", pts}});
  }
  return calibration;
}

}  // namespace

bool HtmlReportData(const RunState& s, const nlohmann::json& report, const TrajectorySequence& points,
                    const std::map<std::string, std::string>& labels, nlohmann::json* out, std::string* error) {
  nlohmann::json data = {{"report", report}, {"units", s.object.units}};
  data["calibration"] = CalibrationData(s);
  std::map<std::string, std::pair<double, int>> per_marker;
  if (!points.ForEach(
          [&](const TrajectorySample& p) {
            auto& [sum_sq, n] = per_marker[p.marker];
            sum_sq += p.rms_distance * p.rms_distance;
            ++n;
            return true;
          },
          error))
    return false;
  // A plot cannot show more than kMaxPlotted points a marker, and a long
  // recording would otherwise make the report (and run's memory) grow.
  constexpr int kMaxPlotted = 2000;
  std::map<std::string, int> seen;
  nlohmann::json trajectories = nlohmann::json::object();
  if (!points.ForEach(
          [&](const TrajectorySample& p) {
            const int stride = (per_marker[p.marker].second + kMaxPlotted - 1) / kMaxPlotted;
            if (seen[p.marker]++ % stride == 0)
              trajectories[p.marker].push_back(
                  {p.time_s, p.point_in_world.x(), p.point_in_world.y(), p.point_in_world.z()});
            return true;
          },
          error))
    return false;
  nlohmann::json markers = nlohmann::json::array();
  for (const auto& [m, acc] : per_marker) {
    const auto label = labels.find(m);
    markers.push_back({{"marker", m},
                       {"label", label == labels.end() ? "" : label->second},
                       {"points", acc.second},
                       {"rms_distance", std::sqrt(acc.first / acc.second)}});
  }
  data["markers"] = markers;
  data["trajectories"] = trajectories;
  *out = std::move(data);
  return true;
}

bool WriteRunOutputs(const RunState& s, const TrajectorySequence& points, const RunOutputOptions& options,
                     std::string* error) {
  RunDirectory dir;
  if (!dir.Open(options.dir, error)) return false;
  for (size_t c = 0; c < s.cameras.size(); ++c) {
    const auto copy = [&, c](const TextSink& sink, std::string* e) { return s.cameras.CopyTo(c, sink, e); };
    if (!dir.Write("cam" + std::to_string(c + 1) + "_uv.csv", copy, error)) return false;
  }
  const nlohmann::json report = ReportJson(s.sync, options.provenance);
  const double rate_hz = 1.0 / s.cameras.Extent(s.sync.reference).frame_period_s;
  const std::string& units = s.object.units;
  const bool ok =
      dir.WriteText("dlt.csv", FormatDltCsv(s.calibration.dlts), error) &&
      dir.WriteText("report.json", report.dump(1) + "\n", error) &&
      dir.Write(
          "points3d.csv", [&](const TextSink& f, std::string* e) { return WritePointsCsv(points, f, e); }, error) &&
      dir.Write(
          "points3d.trc",
          [&](const TextSink& f, std::string* e) {
            return WriteTrc(points, rate_hz, units, "points3d.trc", options.labels, f, e);
          },
          error) &&
      dir.Write(
          "points3d.c3d",
          [&](const TextSink& f, std::string* e) { return WriteC3d(points, rate_hz, units, options.labels, f, e); },
          error) &&
      dir.Write(
          "report.html",
          [&](const TextSink& f, std::string* e) {
            nlohmann::json data;
            return HtmlReportData(s, report, points, options.labels, &data, e) && f(FormatHtmlReport(data), e);
          },
          error);
  if (ok) dir.Keep();
  return ok;
}

}  // namespace dltsync
