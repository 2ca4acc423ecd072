// The pipeline's last stage: run's directory of results (interface.md,
// "run"): cam<N>_uv.csv from the digitised spool, dlt.csv, report.json,
// points3d.csv, .trc, .c3d and report.html. Each file is written whole or
// not at all (io/atomic_file.h), one after the other, so the outputs never
// sit in memory together; if one fails, or the process is interrupted,
// what this call wrote is removed, and the directory if it made it.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "dltsync/core/trajectory.h"
#include "dltsync/io/points_csv.h"
#include "dltsync/io/report_json.h"
#include "dltsync/io/run_report.h"
#include "pipeline/run.h"

namespace dltsync {

struct RunOutputOptions {
  std::string dir;
  MarkerSet markers;  // labels for the TRC and C3D; labels and segments for the report
  Provenance provenance;
  // The TRC and C3D hold the moving markers: the calibration object's points
  // only with this set (points3d.csv always holds every marker), or when
  // nothing else was reconstructed.
  bool object_points_in_trc = false;
};

bool WriteRunOutputs(const RunState& state, const TrajectorySequence& points, const RunOutputOptions& options,
                     std::string* error);

// The report model (io/run_report.h) that report.json and report.html are
// written from: the sync, the calibration per camera, each marker's RMS
// plane distance and its trajectory (every k-th point, at most 2000 a
// marker). Two passes over the points, which may be spooled.
bool BuildRunReport(const RunState& state, const TrajectorySequence& points, const RunOutputOptions& options,
                    RunReport* report, std::string* error);

}  // namespace dltsync
