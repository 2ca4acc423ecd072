// What a run reports, as one plain model: the sync report (report.json,
// io/report_json.h) and what report.html shows beyond it (io/html_report.h),
// both written from this one struct.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "dltsync/core/sync_types.h"
#include "dltsync/io/report_json.h"

namespace dltsync {

struct CameraCalibrationReport {
  std::string camera;
  int parameters = 11;  // the DLT used
  int recommended = 0;  // by the held-out errors; 0: none
  struct Model {
    int parameters = 11;
    double rms_reprojection_px = 0.0;
    double rms_held_out_px = 0.0;
  };
  std::vector<Model> models;                                 // those that could be fitted
  std::vector<std::pair<std::string, double>> point_errors;  // control point, reprojection error px
};

struct MarkerReport {
  std::string marker;
  std::string label;          // from --markers, or empty
  int points = 0;             // 3D samples reconstructed (not those filled across gaps)
  double rms_distance = 0.0;  // RMS of r over them, object units
};

// Where a camera's DLT puts it (dlt/camera_geometry.h), object units.
struct CameraPlacement {
  std::string camera;
  std::array<double, 3> centre{};
  std::array<double, 3> axis{};  // unit principal axis, the way it looks
};

struct ObjectPointReport {
  std::string name;
  std::array<double, 3> xyz{};
};

struct RunReport {
  SyncResult sync;
  Provenance provenance;
  std::string units = "m";
  std::vector<CameraCalibrationReport> calibration;  // empty when the DLTs were given
  std::vector<MarkerReport> markers;
  std::vector<CameraPlacement> placements;                    // cameras whose DLT is a camera
  std::vector<ObjectPointReport> object_points;               // the calibration object's
  std::vector<std::pair<std::string, std::string>> segments;  // marker pairs of the stick figure
  // marker -> [t_s, x, y, z, r] samples, r the RMS plane distance (NaN where
  // filled across a gap); at most a few thousand a marker
  std::map<std::string, std::vector<std::array<double, 5>>> trajectories;
};

}  // namespace dltsync
