#include "pipeline/stages.h"

#include <algorithm>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "dltsync/io/interrupt_cleanup.h"
#include "dltsync/io/marker_positions.h"
#include "dltsync/video/video_writer.h"

namespace dltsync {
namespace {
double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
}  // namespace

// One frame of the overlay video: the frame, its detections, their trails.
bool DrawOverlay(const DecodedFrame& frame, const DetectResult& result, size_t first_row, const std::string& path,
                 std::unique_ptr<VideoWriter>* writer, std::map<std::string, std::deque<cv::Point2f>>* trails,
                 std::string* error) {
  const int w = frame.gray.width & ~1, h = frame.gray.height & ~1;
  if (!*writer) {
    VideoWriterOptions o;
    o.width = w;
    o.height = h;
    o.crf = 23;
    *writer = std::make_unique<VideoWriter>();
    if (!(*writer)->Open(path, o, error)) return false;
  }
  cv::Mat image(h, w, CV_8UC1);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) image.at<std::uint8_t>(v, u) = frame.gray.at(u, v);
  for (size_t i = first_row; i < result.rows.size(); ++i) {
    const DigitisedRow& r = result.rows[i];
    // Rows are in full-frame coordinates; a field's image is half height.
    const cv::Point2f p(static_cast<float>(r.u_px),
                        static_cast<float>(frame.field_parity < 0 ? r.v_px : (r.v_px - frame.field_parity) / 2));
    auto& trail = (*trails)[r.marker];
    trail.push_back(p);
    while (trail.size() > 50) trail.pop_front();
    for (size_t k = 1; k < trail.size(); ++k) cv::line(image, trail[k - 1], trail[k], cv::Scalar(255), 1);
    cv::circle(image, p, 6, cv::Scalar(255), 2);
    cv::circle(image, p, 7, cv::Scalar(0), 1);
    cv::putText(image, r.marker, p + cv::Point2f(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255), 1);
  }
  return (*writer)->Write({w, h, static_cast<int>(image.step), image.data}, error);
}

bool DetectVideo(const std::string& media, const VideoReaderOptions& video, const TagTrackerOptions& tags,
                 const std::function<void(int)>& progress, DetectResult* result, std::string* error,
                 const CharucoBoardSpec* aruco, const std::string& overlay_path, const DetectionStream& stream,
                 const BlobTrackerOptions* blobs) {
  *result = DetectResult{};
  VideoReader reader;
  if (!reader.Open(media, video, error)) return false;
  // One detector per kind of marker asked for (libapriltag's decoding tables
  // alone take 73 MB for tag36h11).
  std::unique_ptr<TagTracker> tracker;
  if (!aruco && !blobs) {
    tracker = std::make_unique<TagTracker>(tags);
    if (!tracker->ok()) {
      *error = "unknown tag family '" + tags.detector.family + "'";
      return false;
    }
  }
  std::unique_ptr<CharucoDetector> charuco;
  if (aruco) charuco = std::make_unique<CharucoDetector>(*aruco);
  std::unique_ptr<BlobTracker> blob_tracker;
  if (blobs) blob_tracker = std::make_unique<BlobTracker>(*blobs);
  std::unique_ptr<VideoWriter> overlay;
  const std::string overlay_temp = overlay_path + ".partial.mp4";
  InterruptGuard unfinished;
  if (!overlay_path.empty()) unfinished.Add(overlay_temp);
  std::map<std::string, std::deque<cv::Point2f>> trails;
  DecodedFrame frame;
  // Hands this frame's rows to the stream (and forgets them) when there is one.
  const auto pass_on = [&](size_t first_row) {
    result->detections += static_cast<long long>(result->rows.size() - first_row);
    if (!stream) return true;
    const bool ok = stream(*result, first_row, error);
    result->rows.clear();
    result->decision_margin.clear();
    result->hamming.clear();
    return ok;
  };
  while (reader.Next(&frame)) {
    const size_t first_row = result->rows.size();
    if (charuco) {
      for (const ArucoPoint& p : charuco->Detect(frame.gray)) {
        const double v = frame.field_parity < 0 ? p.uv_px.y() : 2.0 * p.uv_px.y() + frame.field_parity;
        result->rows.push_back({frame.index, frame.time_s, p.name, p.uv_px.x(), v});
        result->decision_margin.push_back(0.0);
        result->hamming.push_back(0);
      }
      if (progress && frame.index % 10 == 0) progress(frame.index + 1);
      if (!overlay_path.empty() && !DrawOverlay(frame, *result, first_row, overlay_temp, &overlay, &trails, error)) {
        std::error_code ignored;
        std::filesystem::remove(overlay_temp, ignored);
        return false;
      }
      if (!pass_on(first_row)) return false;
      continue;
    }
    if (blob_tracker) {
      // Field rows back to full-frame rows, as for tags; the margin column
      // holds the blob's peak contrast (grey levels).
      for (const TrackedBlob& b : blob_tracker->Process(frame.gray, frame.time_s)) {
        const Eigen::Vector2d& c = b.blob.centre_px;
        const double v = frame.field_parity < 0 ? c.y() : 2.0 * c.y() + frame.field_parity;
        result->rows.push_back({frame.index, frame.time_s, b.name, c.x(), v});
        result->decision_margin.push_back(b.blob.contrast);
        result->hamming.push_back(0);
      }
    } else {
      for (const TagDetection& d : tracker->Process(frame.gray, frame.time_s)) {
        // Field rows back to full-frame rows: field row j is frame row 2 j + parity.
        const double v = frame.field_parity < 0 ? d.centre_px.y() : 2.0 * d.centre_px.y() + frame.field_parity;
        result->rows.push_back({frame.index, frame.time_s, "tag" + std::to_string(d.id), d.centre_px.x(), v});
        result->decision_margin.push_back(d.decision_margin);
        result->hamming.push_back(d.hamming);
      }
    }
    if (progress && frame.index % 10 == 0) progress(frame.index + 1);
    if (!overlay_path.empty() && !DrawOverlay(frame, *result, first_row, overlay_temp, &overlay, &trails, error)) {
      std::error_code ignored;
      std::filesystem::remove(overlay_temp, ignored);
      return false;
    }
    if (!pass_on(first_row)) return false;
  }
  // The overlay is kept only if the digitisation succeeded.
  std::error_code ec;
  const auto fail = [&](const std::string& message) {
    *error = message;
    overlay.reset();
    if (!overlay_path.empty()) std::filesystem::remove(overlay_temp, ec);
    return false;
  };
  const DecodeStats& s = result->stats = reader.stats();
  result->full_frame_passes = tracker ? tracker->full_frame_passes() : 0;
  result->roi_passes = tracker ? tracker->roi_passes() : 0;
  if (!reader.error().empty() || s.truncated)
    return fail(media + ": the video is damaged or truncated: decoded " + std::to_string(s.frames) + " frames" +
                (s.container_duration_s > 0
                     ? " of the " +
                           std::to_string(static_cast<int>(std::lround(s.container_duration_s * s.nominal_fps))) +
                           " its container declares"
                     : std::string()) +
                (reader.error().empty() ? "" : " (" + reader.error() + ")"));
  if (s.frames == 0) return fail(media + ": no frame could be decoded");
  if (result->detections == 0)
    return fail(media + ": no " +
                (blobs   ? std::string(blobs->blobs.bright ? "bright" : "dark") + " blob"
                 : aruco ? aruco->dictionary
                         : tags.detector.family) +
                " marker found in " + std::to_string(s.frames) + " frames");
  if (overlay) {
    if (!overlay->Close(error)) return fail(*error);
    std::filesystem::rename(overlay_temp, overlay_path, ec);
    if (ec) return fail(overlay_path + ": " + ec.message());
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

bool MakeBlobTrackerOptions(bool bright, double min_contrast, const std::string& names_path,
                            BlobTrackerOptions* options, std::string* error) {
  *options = BlobTrackerOptions{};
  options->blobs.bright = bright;
  options->blobs.min_contrast = min_contrast;
  if (!options->blobs.IsValid(error)) return false;
  std::vector<MarkerPosition> names;
  if (!names_path.empty() && !ReadMarkerPositions(names_path, &names, error)) {
    *error = "--blob-names " + *error;
    return false;
  }
  for (const auto& [name, uv] : names) options->names.push_back({name, uv});
  return true;
}

std::string DetectionsCsvHeader() { return "frame,time_s,marker,u,v,decision_margin,hamming\n"; }

std::string FormatDetectionLines(const DetectResult& r, size_t first) {
  std::string csv;
  char line[256];
  for (size_t i = first; i < r.rows.size(); ++i) {
    const DigitisedRow& row = r.rows[i];
    std::snprintf(line, sizeof line, "%d,%.9f,%s,%.4f,%.4f,%.2f,%d\n", row.frame, row.time_s, row.marker.c_str(),
                  row.u_px, row.v_px, r.decision_margin[i], r.hamming[i]);
    csv += line;
  }
  return csv;
}

std::string FormatDetections(const DetectResult& r) { return DetectionsCsvHeader() + FormatDetectionLines(r); }

bool CalibrateCameras(const CalibrationObject& object, const std::vector<CameraData>& cameras, int first, int last,
                      int parameters, CalibrationResult* result, std::string* error) {
  return CalibrateCameras(object, CamerasInMemory(cameras), first, last, parameters, result, error);
}

bool CalibrateCameras(const CalibrationObject& object, const CameraSource& cameras, int first, int last,
                      int parameters, CalibrationResult* result, std::string* error) {
  *result = CalibrationResult{};
  // The object's tracks are read a few at a time, at most about this many
  // samples at once, so that a long recording is not whole in memory.
  constexpr size_t kMaxSamplesLoaded = 1 << 20;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (size_t c = 0; c < cameras.size(); ++c) {
    const CameraData& cam = cameras.Extent(c);
    const double frames = std::max(1.0, (cam.last_time_s - cam.first_time_s) / std::max(cam.frame_period_s, 1e-9));
    const size_t per_load = std::max<size_t>(1, static_cast<size_t>(kMaxSamplesLoaded / frames));
    std::map<std::string, Eigen::Vector2d> medians;
    std::set<std::string> group;
    const auto measure = [&]() {
      std::shared_ptr<const CameraData> data;
      if (!cameras.Load(c, {{-kInf, kInf}}, &group, &data, error)) return false;
      for (const Track& t : data->tracks) {
        std::vector<double> u, v;
        for (const auto& s : t.samples)
          if (s.frame >= first && s.frame <= last) u.push_back(s.u_px), v.push_back(s.v_px);
        if (!u.empty()) medians[t.marker] = {Median(u), Median(v)};
      }
      group.clear();
      return true;
    };
    for (const auto& p : object.points) {
      if (cam.Find(p.name) == nullptr) continue;
      group.insert(p.name);
      if (group.size() >= per_load && !measure()) return false;
    }
    if (!group.empty() && !measure()) return false;
    std::vector<ControlPointObservation> points;
    for (const auto& p : object.points) {
      const auto m = medians.find(p.name);
      if (m != medians.end()) points.push_back({p.name, p.xyz, m->second});
    }
    if (points.empty()) {
      *error = cam.name + ": none of the object's " + std::to_string(object.points.size()) + " points (" +
               object.points.front().name + ", ...) is among this camera's markers; check the object file's names";
      return false;
    }
    std::vector<DltModelAssessment> models = AssessDltModels(points);
    const int recommended = RecommendDltModel(models);
    const int used = parameters == 0 && recommended != 0 ? recommended : (parameters == 0 ? 11 : parameters);
    const DltCalibration& cal = models[used == 11 ? 0 : used == 12 ? 1 : 2].calibration;
    if (!cal.ok()) {
      *error = cam.name + ": " + cal.message + " (" + std::to_string(points.size()) + " of the object's " +
               std::to_string(object.points.size()) + " points were seen)";
      return false;
    }
    result->dlts.push_back(cal.dlt);
    result->per_camera.push_back(cal);
    result->models.push_back(std::move(models));
    result->recommended.push_back(recommended);
    result->observations.push_back(points);
  }
  if (result->dlts.size() >= 2) result->dlt_error = ComputeDltError(result->dlts, result->observations);
  return true;
}

void PrintCalibration(const CalibrationResult& r, const std::vector<CameraData>& cameras, const std::string& units) {
  for (size_t c = 0; c < r.per_camera.size(); ++c) {
    const DltCalibration& cal = r.per_camera[c];
    const auto worst = std::max_element(cal.reprojection_error_px.begin(), cal.reprojection_error_px.end());
    std::printf("%s: %zu control points; model: reprojection RMS, held-out RMS (px)\n", cameras[c].name.c_str(),
                r.observations[c].size());
    for (const DltModelAssessment& m : r.models[c]) {
      const bool used = m.parameters == r.dlts[c].parameter_count();
      if (m.calibration.ok())
        std::printf("  %2d: %.3f, %.3f%s%s\n", m.parameters, m.calibration.rms_reprojection_px, m.rms_held_out_px,
                    m.parameters == r.recommended[c] ? "  recommended" : "", used ? "  used" : "");
      else
        std::printf("  %2d: %s\n", m.parameters, m.calibration.message.c_str());
    }
    std::printf("  worst point under the DLT used: %s %.3f px\n",
                r.observations[c][worst - cal.reprojection_error_px.begin()].name.c_str(), *worst);
    if (r.recommended[c] != 0 && r.recommended[c] != r.dlts[c].parameter_count())
      std::printf("  note: the held-out errors favour the %d-parameter DLT here (--model %d)\n", r.recommended[c],
                  r.recommended[c]);
  }
  if (r.dlts.size() >= 2)
    std::printf("DLT error (control points reconstructed from all cameras): %.4f %s RMS over %d points\n",
                r.dlt_error.rms_error, units.c_str(), r.dlt_error.points_used);
}

}  // namespace dltsync
