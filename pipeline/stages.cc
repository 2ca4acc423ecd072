#include "pipeline/stages.h"

#include <algorithm>
#include <cstdio>
#include <memory>

namespace dltsync {
namespace {
double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
}  // namespace

bool DetectVideo(const std::string& media, const VideoReaderOptions& video, const TagTrackerOptions& tags,
                 const std::function<void(int)>& progress, DetectResult* result, std::string* error,
                 const CharucoBoardSpec* aruco) {
  *result = DetectResult{};
  VideoReader reader;
  if (!reader.Open(media, video, error)) return false;
  TagTracker tracker(tags);
  if (!tracker.ok()) {
    *error = "unknown tag family '" + tags.detector.family + "'";
    return false;
  }
  std::unique_ptr<CharucoDetector> charuco;
  if (aruco) charuco = std::make_unique<CharucoDetector>(*aruco);
  DecodedFrame frame;
  while (reader.Next(&frame)) {
    if (charuco) {
      for (const ArucoPoint& p : charuco->Detect(frame.gray)) {
        const double v = frame.field_parity < 0 ? p.uv_px.y() : 2.0 * p.uv_px.y() + frame.field_parity;
        result->rows.push_back({frame.index, frame.time_s, p.name, p.uv_px.x(), v});
        result->decision_margin.push_back(0.0);
        result->hamming.push_back(0);
      }
      if (progress && frame.index % 10 == 0) progress(frame.index + 1);
      continue;
    }
    for (const TagDetection& d : tracker.Process(frame.gray, frame.time_s)) {
      // Field rows back to full-frame rows: field row j is frame row 2 j + parity.
      const double v = frame.field_parity < 0 ? d.centre_px.y() : 2.0 * d.centre_px.y() + frame.field_parity;
      result->rows.push_back({frame.index, frame.time_s, "tag" + std::to_string(d.id), d.centre_px.x(), v});
      result->decision_margin.push_back(d.decision_margin);
      result->hamming.push_back(d.hamming);
    }
    if (progress && frame.index % 10 == 0) progress(frame.index + 1);
  }
  const DecodeStats& s = result->stats = reader.stats();
  result->full_frame_passes = tracker.full_frame_passes();
  result->roi_passes = tracker.roi_passes();
  if (!reader.error().empty() || s.truncated) {
    *error = media + ": the video is damaged or truncated: decoded " + std::to_string(s.frames) + " frames" +
             (reader.error().empty() ? "" : " (" + reader.error() + ")");
    return false;
  }
  if (s.frames == 0) {
    *error = media + ": no frame could be decoded";
    return false;
  }
  if (result->rows.empty()) {
    *error = media + ": no " + (aruco ? aruco->dictionary : tags.detector.family) + " marker found in " +
             std::to_string(s.frames) + " frames";
    return false;
  }
  char line[256];
  if (s.repeated_timestamps) {
    std::snprintf(line, sizeof line, "%d frames repeat the previous timestamp", s.repeated_timestamps);
    result->warnings.push_back(line);
  }
  if (s.timestamp_gaps) {
    std::snprintf(line, sizeof line, "%d timestamp gaps longer than 1.5 frames (dropped frames?)", s.timestamp_gaps);
    result->warnings.push_back(line);
  }
  if (s.variable_frame_rate) {
    std::snprintf(line, sizeof line, "variable frame rate: steps from %.3f to %.3f ms; the CSV keeps the true times",
                  s.min_step_s * 1e3, s.max_step_s * 1e3);
    result->warnings.push_back(line);
  }
  if (s.container_frames > 0 && s.container_frames != s.frames) {
    std::snprintf(line, sizeof line, "the container claims %lld frames, %d were decoded", s.container_frames, s.frames);
    result->warnings.push_back(line);
  }
  if (s.rotation_deg != 0.0) {
    std::snprintf(line, sizeof line, "rotation metadata of %.0f degrees: coordinates are of the stored frames",
                  s.rotation_deg);
    result->warnings.push_back(line);
  }
  return true;
}

std::string FormatDetections(const DetectResult& r) {
  std::string csv = "frame,time_s,marker,u,v,decision_margin,hamming\n";
  char line[256];
  for (size_t i = 0; i < r.rows.size(); ++i) {
    const DigitisedRow& row = r.rows[i];
    std::snprintf(line, sizeof line, "%d,%.9f,%s,%.4f,%.4f,%.2f,%d\n", row.frame, row.time_s, row.marker.c_str(),
                  row.u_px, row.v_px, r.decision_margin[i], r.hamming[i]);
    csv += line;
  }
  return csv;
}

bool CalibrateCameras(const CalibrationObject& object, const std::vector<CameraData>& cameras, int first, int last,
                      CalibrationResult* result, std::string* error) {
  *result = CalibrationResult{};
  for (const CameraData& cam : cameras) {
    std::vector<ControlPointObservation> points;
    for (const auto& p : object.points) {
      const Track* t = cam.Find(p.name);
      if (t == nullptr) continue;
      std::vector<double> u, v;
      for (const auto& s : t->samples)
        if (s.frame >= first && s.frame <= last) u.push_back(s.u_px), v.push_back(s.v_px);
      if (!u.empty()) points.push_back({p.name, p.xyz, {Median(u), Median(v)}});
    }
    const DltCalibration cal = CalibrateDlt(points);
    if (!cal.ok()) {
      *error = cam.name + ": " + cal.message + " (" + std::to_string(points.size()) + " of the object's " +
               std::to_string(object.points.size()) + " points were seen)";
      return false;
    }
    result->dlts.push_back(cal.dlt);
    result->per_camera.push_back(cal);
    result->observations.push_back(points);
  }
  if (result->dlts.size() >= 2) result->dlt_error = ComputeDltError(result->dlts, result->observations);
  return true;
}

void PrintCalibration(const CalibrationResult& r, const std::vector<CameraData>& cameras, const std::string& units) {
  for (size_t c = 0; c < r.per_camera.size(); ++c) {
    const DltCalibration& cal = r.per_camera[c];
    const auto worst = std::max_element(cal.reprojection_error_px.begin(), cal.reprojection_error_px.end());
    std::printf("%s: %zu control points, reprojection RMS %.3f px (worst %s %.3f px)\n", cameras[c].name.c_str(),
                r.observations[c].size(), cal.rms_reprojection_px,
                r.observations[c][worst - cal.reprojection_error_px.begin()].name.c_str(), *worst);
  }
  if (r.dlts.size() >= 2)
    std::printf("DLT error (control points reconstructed from all cameras): %.4f %s RMS over %d points\n",
                r.dlt_error.rms_error, units.c_str(), r.dlt_error.points_used);
}

}  // namespace dltsync
