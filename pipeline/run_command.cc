// dltsync run VIDEO1 VIDEO2 [...] --object OBJECT.json --out DIR
// dltsync check-genlock VIDEO1 VIDEO2 [...] --object OBJECT.json
// Decode and digitise every video (two at a time, one per core), calibrate
// each camera from the object's points, synchronise, and (run) reconstruct;
// run writes into DIR, each file whole, and removes what it wrote if a
// stage fails.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <set>
#include <thread>

#include "dltsync/io/atomic_file.h"
#include "dltsync/io/c3d.h"
#include "dltsync/io/digitised_spool.h"
#include "dltsync/io/dlt_csv.h"
#include "dltsync/io/html_report.h"
#include "dltsync/io/interrupt_cleanup.h"
#include "dltsync/io/points_csv.h"
#include "dltsync/io/report_json.h"
#include "dltsync/io/trajectory_spool.h"
#include "dltsync/io/uv_csv.h"
#include "dltsync/sync/drift.h"
#include "dltsync/sync/offset_search.h"
#include "dltsync/sync/trajectories.h"
#include "pipeline/commands.h"
#include "pipeline/inputs.h"
#include "pipeline/stages.h"

namespace dltsync {
namespace {

namespace fs = std::filesystem;

struct RunArgs {
  const CLI::App* app = nullptr;  // for the options used, in the report
  std::vector<std::string> videos;
  std::string object_path;
  std::string out_dir;
  std::string dlt_path;
  std::string calib_frames;
  std::string family = "tag36h11";
  bool refine_by_coverage = false;
  std::string fields = "auto";
  SyncCliOptions sync;
  int model = 11;
  bool force = false;
  std::string markers_path;
  std::string dltdv;
  int fill_gaps = 0;
  bool smooth = false;
  std::vector<std::string> calib_videos;
  std::string blobs;                    // "", bright or dark
  std::vector<std::string> blob_names;  // one marker set per video
  double blob_min_contrast = 40.0;
};

void AddCommonOptions(CLI::App* app, RunArgs* args) {
  app->add_option("videos", args->videos, "the videos, one per camera, in order (at least 2)")
      ->required()
      ->expected(2, 1 << 20);
  app->add_option("--object", args->object_path, "calibration object JSON (interface.md)")->required();
  app->add_option("--dlt", args->dlt_path, "use these DLTs instead of calibrating from the videos");
  app->add_option("--calib-video", args->calib_videos,
                  "calibrate from these videos of the object, one per camera, in order");
  app->add_option("--calib-frames", args->calib_frames,
                  "calibrate from frames A:B (default: every frame, the object standing still)");
  app->add_option("--family", args->family, "AprilTag family")->default_val("tag36h11");
  AddTagCentresOption(app, &args->refine_by_coverage);
  app->add_option("--fields", args->fields, "split interlaced video into fields: auto, off, tff, bff")
      ->check(CLI::IsMember({"auto", "off", "tff", "bff"}))
      ->default_val("auto");
  AddSyncCliOptions(app, &args->sync);
  AddDltModelOption(app, &args->model);
  app->add_option("--dltdv", args->dltdv, "the --dlt file is in DLTdv/Argus's convention; the images' heights, px");
  app->add_option("--blobs", args->blobs,
                  "round blob markers instead of AprilTags: bright (retro-reflective) or dark (painted); needs "
                  "--blob-names for every video, so that the cameras name them alike")
      ->check(CLI::IsMember({"bright", "dark"}));
  app->add_option("--blob-names", args->blob_names,
                  "marker set of one video's blobs at its first frame, {\"markers\": [{\"name\": \"l_wrist\", "
                  "\"uv\": [u, v]}, ...]}; one per video, in order (the object's points among them, unless --dlt)");
  app->add_option("--blob-min-contrast", args->blob_min_contrast, "grey levels a blob stands from its local background")
      ->check(CLI::PositiveNumber)
      ->default_val(40);
}

struct Digitised {
  // Every camera's digitised CSV, spooled to disk as it is found and read
  // back by time by the stages (memory does not grow with the recording):
  // written out as cam*_uv.csv once the run succeeds.
  DigitisedSpool cameras;
  // What digitising saw (warnings, decoding); the rows are not kept here.
  std::vector<DetectResult> detections;
};

bool DigitiseAll(const RunArgs& args, const std::vector<std::string>& videos, Digitised* out, std::string* error) {
  TagTrackerOptions tags;
  tags.detector.family = args.family;
  tags.detector.refine_by_coverage = args.refine_by_coverage;
  tags.detector.threads = 1;  // one video per core instead
  if (!tags.detector.IsValid(error)) return false;
  VideoReaderOptions video;
  video.fields = ParseFields(args.fields);
  const size_t n = videos.size();
  // Blobs: each video's own marker set names its blobs, the same names in
  // every camera (without one, blob1, blob2, ... would mean different
  // markers in different cameras).
  std::vector<BlobTrackerOptions> blobs;
  if (!args.blobs.empty()) {
    if (args.blob_names.size() != n) {
      *error = "--blobs: give one --blob-names marker set per video (" + std::to_string(n) + "), in order; " +
               std::to_string(args.blob_names.size()) + " given";
      return false;
    }
    blobs.resize(n);
    for (size_t i = 0; i < n; ++i)
      if (!MakeBlobTrackerOptions(args.blobs == "bright", args.blob_min_contrast, args.blob_names[i], &blobs[i],
                                  error))
        return false;
  } else if (!args.blob_names.empty()) {
    *error = "--blob-names needs --blobs bright|dark";
    return false;
  }
  out->detections.assign(n, {});
  std::vector<std::string> names;
  for (size_t i = 0; i < n; ++i) names.push_back("cam" + std::to_string(i + 1));
  if (!out->cameras.Open(names, DetectionsCsvHeader(), error)) return false;
  std::vector<std::string> errors(n);
  std::vector<char> ok(n, 0);
  std::vector<std::atomic<int>> done(n);
  const bool tty = isatty(STDERR_FILENO);
  std::atomic<size_t> next{0};
  const auto work = [&] {
    for (size_t i = next++; i < n; i = next++)
      ok[i] = DetectVideo(
          videos[i], video, tags, [&, i](int f) { done[i] = f; }, &out->detections[i], &errors[i], nullptr, "",
          [&, i](const DetectResult& r, size_t first, std::string* e) {
            return out->cameras.Append(i, r.rows, first, FormatDetectionLines(r, first), e);
          },
          blobs.empty() ? nullptr : &blobs[i]);
  };
  std::vector<std::thread> pool;
  const unsigned threads = std::max(1u, std::min<unsigned>(2, std::thread::hardware_concurrency()));
  for (unsigned t = 0; t < threads; ++t) pool.emplace_back(work);
  while (tty && next.load() <= n) {
    std::string line = "\rdigitising:";
    for (size_t i = 0; i < n; ++i) line += " cam" + std::to_string(i + 1) + " " + std::to_string(done[i].load());
    std::fprintf(stderr, "%s frames", line.c_str());
    if (next.load() >= n + threads) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  for (auto& t : pool) t.join();
  if (tty) std::fprintf(stderr, "\n");
  for (size_t i = 0; i < n; ++i) {
    if (!ok[i]) {
      *error = errors[i];
      return false;
    }
    for (const std::string& w : out->detections[i].warnings)
      std::cerr << "warning: " << videos[i] << ": " << w << "\n";
    if (!out->cameras.Finish(i, error)) {
      *error = videos[i] + ": " + *error;
      return false;
    }
  }
  return true;
}

// Everything run and check-genlock share: digitise, calibrate, synchronise.
struct Synchronised {
  Digitised digitised;
  CalibrationObject object;
  CalibrationResult calibration;
  SyncResult sync;
  SyncOptions options;
};

bool Synchronise(const RunArgs& args, Synchronised* s, std::string* error) {
  if (!ReadObjectJson(args.object_path, &s->object, error)) return false;
  int first = 0, last = std::numeric_limits<int>::max();
  if (!args.calib_frames.empty() && !ParseFrameRange(args.calib_frames, &first, &last)) {
    *error = "--calib-frames '" + args.calib_frames + "': expected A:B with 0 <= A <= B";
    return false;
  }
  if (args.sync.reference < 1 || args.sync.reference > static_cast<int>(args.videos.size())) {
    *error = "--reference " + std::to_string(args.sync.reference) + ": there are " +
             std::to_string(args.videos.size()) + " videos";
    return false;
  }
  if (!args.calib_videos.empty() && !args.blobs.empty()) {
    *error = "--calib-video digitises AprilTags only: with --blobs, calibrate from the trial videos or give --dlt";
    return false;
  }
  if (!args.calib_videos.empty() && (args.calib_videos.size() != args.videos.size() || !args.dlt_path.empty())) {
    *error = "--calib-video: give one per camera (" + std::to_string(args.videos.size()) + "), and not with --dlt";
    return false;
  }
  if (!DigitiseAll(args, args.videos, &s->digitised, error)) return false;
  const auto& cameras = s->digitised.cameras;
  if (!args.dlt_path.empty()) {
    std::vector<double> heights;
    if (!args.dltdv.empty() && !ParseHeights(args.dltdv, &heights)) {
      *error = "--dltdv '" + args.dltdv + "': expected image heights in px";
      return false;
    }
    if (!LoadDlts(args.dlt_path, cameras.size(), &s->calibration.dlts, error, heights)) return false;
  } else {
    // The object's points must be what the videos show.
    for (size_t c = 0; c < cameras.size(); ++c) {
      if (!args.calib_videos.empty()) break;  // checked by the calibration itself
      const CameraData& cam = cameras.Extent(c);
      int seen = 0;
      for (const auto& p : s->object.points) seen += cam.Find(p.name) != nullptr;
      if (seen == 0) {
        *error = cam.name + ": none of the object's " + std::to_string(s->object.points.size()) + " points (" +
                 s->object.points.front().name +
                 ", ...) is among the markers found; check the object file and --family (or --blob-names)";
        return false;
      }
    }
    if (!args.calib_videos.empty()) {
      Digitised calib;
      if (!DigitiseAll(args, args.calib_videos, &calib, error)) return false;
      if (!CalibrateCameras(s->object, calib.cameras, first, last, args.model, &s->calibration, error)) return false;
    } else if (!CalibrateCameras(s->object, cameras, first, last, args.model, &s->calibration, error)) {
      return false;
    }
  }
  s->options.reference = args.sync.reference - 1;
  s->options.max_offset_s = args.sync.max_offset_s;
  s->options.free_rate = args.sync.rate == "free";
  s->options.tolerance_s = args.sync.tolerance_s;
  s->options.sync_span_s = args.sync.span_s;
  s->sync = FindOffsets(cameras, s->calibration.dlts, s->options);
  if (!s->sync.ok) {
    *error = s->sync.message;
    return false;
  }
  return true;
}

void PrintSummary(const Synchronised& s) {
  for (const CameraSync& c : s.sync.cameras) {
    if (c.is_reference) continue;
    std::printf("%s: offset %+.3f ms = %+.4f frames, 95%% interval [%+.3f, %+.3f] ms%s\n", c.name.c_str(),
                c.offset_s * 1e3, c.offset_s / c.frame_period_s, c.ci95_s[0] * 1e3, c.ci95_s[1] * 1e3,
                c.note.empty() ? "" : (" (" + c.note + ")").c_str());
  }
  std::printf("genlock: %s: %s\n", ToString(s.sync.genlock), s.sync.reason.c_str());
  if (!s.calibration.per_camera.empty()) {
    std::printf("DLT parameters");
    for (const Dlt& d : s.calibration.dlts) std::printf(" %d", d.parameter_count());
    std::printf("; reprojection RMS");
    for (const auto& c : s.calibration.per_camera) std::printf(" %.3f", c.rms_reprojection_px);
    std::printf(" px; DLT error %.4f %s over %d points\n", s.calibration.dlt_error.rms_error, s.object.units.c_str(),
                s.calibration.dlt_error.points_used);
  }
  std::printf("used %d moving markers over %d reference frames; R = %.4g %s\n", s.sync.markers_used, s.sync.frames_used,
              s.sync.global_rms_distance, s.object.units.c_str());
}

// What report.html shows beyond report.json.
// Two passes over the 3D samples, which may be spooled: the per-marker
// figures, then the points plotted.
bool HtmlData(const Synchronised& s, const nlohmann::json& report, const TrajectorySequence& points,
              const std::map<std::string, std::string>& labels, nlohmann::json* out, std::string* error) {
  nlohmann::json data = {{"report", report}, {"units", s.object.units}};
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
    calibration.push_back({{"camera", s.digitised.cameras.Extent(c).name},
                           {"parameters", s.calibration.dlts[c].parameter_count()},
                           {"recommended", s.calibration.recommended[c]},
                           {"models", models},
                           {"points", pts}});
  }
  data["calibration"] = calibration;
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
  // The plots show at most kMaxPlotted points per marker (every k-th): a
  // plot cannot show more, and a long recording would otherwise make the
  // report (and run's memory) grow with its length.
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

int RunRun(const RunArgs& args) {
  std::string error;
  const fs::path dir(args.out_dir);
  if (fs::exists(dir / "report.json") && !args.force) {
    std::cerr << "dltsync run: " << args.out_dir << " already holds a run; use --force to replace it\n";
    return 1;
  }
  std::map<std::string, std::string> labels;
  if (!args.markers_path.empty() && !ReadMarkerSet(args.markers_path, &labels, &error)) {
    std::cerr << "dltsync run: " << error << "\n";
    return 1;
  }
  Synchronised s;
  if (!Synchronise(args, &s, &error)) {
    std::cerr << "dltsync run: " << error << "\n";
    return 1;
  }
  const auto& cameras = s.digitised.cameras;
  const bool created = !fs::exists(dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::cerr << "dltsync run: " << args.out_dir << ": cannot create (" << ec.message() << ")\n";
    return 1;
  }
  // Interrupted while writing: no file of this run is left, nor the directory.
  InterruptGuard unfinished;
  if (created) unfinished.Add(dir.string(), true);
  std::vector<fs::path> written;
  // Each file is formatted, written and let go before the next, so the
  // outputs never sit in memory together; on failure what this run wrote
  // goes.
  // fill writes the file's content to the writer it is given.
  const auto give_up = [&](const std::string& what) {
    std::cerr << "dltsync run: " << what << "; removing what this run wrote\n";
    for (const auto& p : written) fs::remove(p, ec);
    if (created) fs::remove_all(dir, ec);
  };
  const auto write_with = [&](const std::string& name,
                              const std::function<bool(AtomicFileWriter*, std::string*)>& fill) {
    AtomicFileWriter file;
    if (!file.Open((dir / name).string(), &error) || !fill(&file, &error) || !file.Commit(&error)) {
      give_up(error);
      return false;
    }
    written.push_back(dir / name);
    unfinished.Add((dir / name).string());
    return true;
  };
  // The long outputs are written piece by piece, never whole in memory.
  const auto to = [](AtomicFileWriter* f) -> TextSink {
    return [f](const std::string& piece, std::string* e) { return f->Write(piece, e); };
  };
  const auto write = [&](const std::string& name, const std::string& content) {
    return write_with(name, [&](AtomicFileWriter* file, std::string* e) { return file->Write(content, e); });
  };
  // The digitised CSVs first, from their spools.
  for (size_t c = 0; c < cameras.size(); ++c)
    if (!write_with("cam" + std::to_string(c + 1) + "_uv.csv",
                    [&, c](AtomicFileWriter* file, std::string* e) { return cameras.CopyTo(c, file, e); }))
      return 1;
  // The 3D points, window by window of the reference, to a spool (or, to
  // fill gaps or smooth, which work on whole trajectories, into memory).
  std::vector<ClockMapping> mappings;
  for (const CameraSync& c : s.sync.cameras) mappings.push_back({c.offset_s, c.rate});
  const bool whole_trajectories = args.fill_gaps > 0 || args.smooth;
  TrajectorySpool spooled;
  std::vector<TrajectorySample> in_memory;
  const bool reconstructed =
      (whole_trajectories || spooled.Open(&error)) &&
      ReconstructTrajectories(
          cameras, s.options.splines, s.calibration.dlts, mappings, s.sync.reference, s.options.sync_span_s,
          [&](std::vector<TrajectorySample>&& window, std::string* e) {
            if (!whole_trajectories) return spooled.Append(window, e);
            in_memory.insert(in_memory.end(), window.begin(), window.end());
            return true;
          },
          &error);
  if (!reconstructed) {
    give_up("reconstruction: " + error);
    return 1;
  }
  if (whole_trajectories)
    in_memory = FillAndSmooth(in_memory, cameras.FrameTimes(s.sync.reference), args.fill_gaps, args.smooth);
  const TrajectoriesInMemory filled(in_memory);
  const TrajectorySequence& points = whole_trajectories ? static_cast<const TrajectorySequence&>(filled) : spooled;
  Provenance provenance{g_command_line, args.videos, OptionsUsed(*args.app)};
  provenance.inputs.push_back(args.object_path);
  const std::string report_json = FormatReportJson(s.sync, provenance);
  const double rate_hz = 1.0 / cameras.Extent(s.sync.reference).frame_period_s;
  if (!write("dlt.csv", FormatDltCsv(s.calibration.dlts)) || !write("report.json", report_json) ||
      !write_with("points3d.csv", [&](AtomicFileWriter* f, std::string* e) { return WritePointsCsv(points, to(f), e); }) ||
      !write_with("points3d.trc",
                  [&](AtomicFileWriter* f, std::string* e) {
                    return WriteTrc(points, rate_hz, s.object.units, "points3d.trc", labels, to(f), e);
                  }) ||
      !write_with("points3d.c3d",
                  [&](AtomicFileWriter* f, std::string* e) {
                    return WriteC3d(points, rate_hz, s.object.units, labels, to(f), e);
                  }) ||
      !write_with("report.html", [&](AtomicFileWriter* f, std::string* e) {
        nlohmann::json data;
        return HtmlData(s, nlohmann::json::parse(report_json), points, labels, &data, e) &&
               f->Write(FormatHtmlReport(data), e);
      }))
    return 1;
  unfinished.Release();
  PrintSummary(s);
  std::printf("%zu 3D points; results in %s\n", points.size(), args.out_dir.c_str());
  return 0;
}

// The shortest window in which check-genlock looks for drift, s.
constexpr double kMinWindowS = 0.8;

int RunCheckGenlock(const RunArgs& args) {
  std::string error;
  Synchronised s;
  if (!Synchronise(args, &s, &error)) {
    std::cerr << "dltsync check-genlock: " << error << "\n";
    return 1;
  }
  const CameraSync* worst = nullptr;
  for (const CameraSync& c : s.sync.cameras)
    if (!c.is_reference && (!worst || std::abs(c.offset_s) > std::abs(worst->offset_s))) worst = &c;
  GenlockVerdict verdict = s.sync.genlock;
  std::string reason = s.sync.reason;
  // Drift and dropped fields: the offset in windows along the recording.
  const CameraData& ref = s.digitised.cameras.Extent(s.sync.reference);
  const int windows = (ref.last_time_s - ref.first_time_s) >= 3 * kMinWindowS ? 3 : 0;
  std::string drift;
  if (windows > 0) {
    const DriftReport d =
        OffsetsInWindows(s.digitised.cameras, s.calibration.dlts, s.sync, s.options, windows);
    drift = d.summary;
    if (d.moves && verdict == GenlockVerdict::kGenlocked) {
      verdict = GenlockVerdict::kNotGenlocked;
      reason = "the offset moves along the recording";
    }
  } else {
    drift = "recording too short to look for drift in windows";
  }
  std::printf("%s: %s offset %+.3f ms, 95%% interval [%+.3f, %+.3f] ms; %s\n", ToString(verdict), worst->name.c_str(),
              worst->offset_s * 1e3, worst->ci95_s[0] * 1e3, worst->ci95_s[1] * 1e3, reason.c_str());
  std::printf("%s\n", drift.c_str());
  return verdict == GenlockVerdict::kGenlocked ? 0 : 3;
}

}  // namespace

CommandRunner AddRunCommand(CLI::App* app) {
  auto args = std::make_shared<RunArgs>();
  args->app = app;
  AddCommonOptions(app, args.get());
  app->add_option("--out", args->out_dir, "directory for the results")->required();
  app->add_flag("--force", args->force, "replace a run already in --out");
  app->add_option("--fill-gaps", args->fill_gaps,
                  "fill 3D gaps of up to N reference frames with the splines (marked filled)")
      ->check(CLI::NonNegativeNumber);
  app->add_flag("--smooth", args->smooth, "smooth the 3D trajectories with GCV quintic splines");
  app->add_option("--markers", args->markers_path,
                  "marker set JSON: labels for the TRC and C3D, {\"tag0\": \"head\", ...}");
  return [args] { return RunRun(*args); };
}

CommandRunner AddCheckGenlockCommand(CLI::App* app) {
  auto args = std::make_shared<RunArgs>();
  args->app = app;
  AddCommonOptions(app, args.get());
  return [args] { return RunCheckGenlock(*args); };
}

}  // namespace dltsync
