#include "pipeline/outputs.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <set>
#include <vector>

#include "dltsync/dlt/camera_geometry.h"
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

std::vector<CameraCalibrationReport> CalibrationReports(const RunState& s) {
  std::vector<CameraCalibrationReport> reports;
  for (size_t c = 0; c < s.calibration.per_camera.size(); ++c) {
    CameraCalibrationReport r;
    r.camera = s.cameras.Extent(c).name;
    r.parameters = s.calibration.dlts[c].parameter_count();
    r.recommended = s.calibration.recommended[c];
    for (const DltModelAssessment& m : s.calibration.models[c])
      if (m.calibration.ok()) r.models.push_back({m.parameters, m.calibration.rms_reprojection_px, m.rms_held_out_px});
    for (size_t i = 0; i < s.calibration.observations[c].size(); ++i)
      r.point_errors.emplace_back(s.calibration.observations[c][i].name,
                                  s.calibration.per_camera[c].reprojection_error_px[i]);
    reports.push_back(std::move(r));
  }
  return reports;
}

// Where each DLT puts its camera, for the report's 3D view.
std::vector<CameraPlacement> Placements(const RunState& s) {
  std::vector<CameraPlacement> placements;
  for (size_t c = 0; c < s.dlts.size(); ++c) {
    const std::optional<Eigen::Vector3d> centre = CameraCentre(s.dlts[c]);
    if (!centre) continue;
    const Eigen::Vector3d axis = PrincipalAxis(s.dlts[c]);
    placements.push_back(
        {s.cameras.Extent(c).name, {centre->x(), centre->y(), centre->z()}, {axis.x(), axis.y(), axis.z()}});
  }
  return placements;
}

// Each marker's RMS plane distance over its samples, and the samples the
// report draws: every k-th, at most kMaxPlotted a marker, since a plot
// cannot show more and a long recording would otherwise make the report
// (and run's memory) grow. Two passes over the points, which may be spooled.
bool MarkersAndTrajectories(const TrajectorySequence& points, const MarkerSet& markers, RunReport* report,
                            std::string* error) {
  std::map<std::string, std::pair<double, int>> per_marker;
  if (!points.ForEach(
          [&](const TrajectorySample& p) {
            auto& [sum_sq, n] = per_marker[p.marker];
            if (!p.filled) sum_sq += p.rms_distance * p.rms_distance;
            n += !p.filled;
            return true;
          },
          error))
    return false;
  constexpr int kMaxPlotted = 2000;
  std::map<std::string, int> seen;
  if (!points.ForEach(
          [&](const TrajectorySample& p) {
            const int stride = (per_marker[p.marker].second + kMaxPlotted - 1) / kMaxPlotted;
            if (seen[p.marker]++ % std::max(1, stride) == 0)
              report->trajectories[p.marker].push_back(
                  {p.time_s, p.point_in_world.x(), p.point_in_world.y(), p.point_in_world.z(), p.rms_distance});
            return true;
          },
          error))
    return false;
  for (const auto& [m, acc] : per_marker) {
    const auto label = markers.labels.find(m);
    report->markers.push_back({m, label == markers.labels.end() ? "" : label->second, acc.second,
                               acc.second ? std::sqrt(acc.first / acc.second) : 0.0});
  }
  return true;
}

}  // namespace

bool BuildRunReport(const RunState& s, const TrajectorySequence& points, const RunOutputOptions& options,
                    RunReport* report, std::string* error) {
  report->sync = s.sync;
  report->provenance = options.provenance;
  report->units = s.object.units;
  report->calibration = CalibrationReports(s);
  report->placements = Placements(s);
  for (const CalibrationObject::Point& p : s.object.points)
    report->object_points.push_back({p.name, {p.xyz.x(), p.xyz.y(), p.xyz.z()}});
  report->segments = options.markers.segments;
  return MarkersAndTrajectories(points, options.markers, report, error);
}

bool WriteRunOutputs(const RunState& s, const TrajectorySequence& points, const RunOutputOptions& options,
                     std::string* error) {
  RunDirectory dir;
  if (!dir.Open(options.dir, error)) return false;
  for (size_t c = 0; c < s.cameras.size(); ++c) {
    const auto copy = [&, c](const TextSink& sink, std::string* e) { return s.cameras.CopyTo(c, sink, e); };
    if (!dir.Write("cam" + std::to_string(c + 1) + "_uv.csv", copy, error)) return false;
  }
  RunReport report;
  if (!BuildRunReport(s, points, options, &report, error)) return false;
  // The TRC and C3D without the object's points: one more pass to count
  // what is left, only when there is something to leave out.
  std::set<std::string> object_points;
  if (!options.object_points_in_trc)
    for (const CalibrationObject::Point& p : s.object.points) object_points.insert(p.name);
  TrajectoriesWithout moving(points, object_points);
  if (!object_points.empty() && !moving.Count(error)) return false;
  const TrajectorySequence& for_trc = moving.markers().empty() ? points : moving;
  const double rate_hz = 1.0 / s.cameras.Extent(s.sync.reference).frame_period_s;
  const std::string& units = s.object.units;
  const bool ok =
      dir.WriteText("dlt.csv", FormatDltCsv(s.dlts), error) &&
      (!s.sync.calibration.used ||
       dir.WriteText("dlt_before_refinement.csv", FormatDltCsv(s.calibration.dlts), error)) &&
      dir.WriteText("report.json", FormatReportJson(report.sync, report.provenance), error) &&
      dir.Write(
          "points3d.csv", [&](const TextSink& f, std::string* e) { return WritePointsCsv(points, f, e); }, error) &&
      dir.Write(
          "points3d.trc",
          [&](const TextSink& f, std::string* e) {
            return WriteTrc(for_trc, rate_hz, units, "points3d.trc", options.markers.labels, f, e);
          },
          error) &&
      dir.Write(
          "points3d.c3d",
          [&](const TextSink& f, std::string* e) {
            return WriteC3d(for_trc, rate_hz, units, options.markers.labels, f, e);
          },
          error) &&
      dir.WriteText("report.html", FormatHtmlReport(report), error);
  if (ok) dir.Keep();
  return ok;
}

}  // namespace dltsync
