// The accuracy evaluation: the structure of Yeadon & King's Tables 1 to 3 on
// rendered sequences, and each trial's error against the Cramer-Rao bound.
//
// Every trial renders a scene of sample_videos/ (changed: seed, offset, and
// the condition under study) with `dltsync render`, runs `dltsync run` on
// the videos as a user would, and compares what run wrote with the truth:
//   calibration points, DLT error (m): control points reconstructed from the
//     median of their detections with run's dlt.csv, against object.json;
//   fields: reference frames (or fields) in R; R (m): the global RMS distance
//     at the offset found (report.json);
//   sync error (s): offset found minus the true offset;
//   landmark RMS (m): points3d.csv against the true landmarks;
//   pixel noise (px): RMS per coordinate of the digitised landmarks against
//     their true image positions;
//   bound (s): the Cramer-Rao bound (sync/offset_bound.h) for that noise, the
//     true cameras and the true motion, with the markers each camera digitised;
//   bound, calibration free (s): the same with every camera's DLT (the model
//     run chose) unknown too, fixed by the control points each camera saw at
//     the error their detections' medians show against their true image
//     positions, and by the moving markers: the bound of the problem run
//     solves, whose DLTs are not given.
// Writes OUT/accuracy.md and OUT/accuracy.csv (every trial).
// Run: build/bench/accuracy_eval --out bench/results   (about 15 min)
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "dltsync/dlt/calibrate.h"
#include "dltsync/io/atomic_file.h"
#include "dltsync/io/dlt_csv.h"
#include "dltsync/io/object_json.h"
#include "dltsync/io/uv_csv.h"
#include "dltsync/sync/offset_bound.h"
#include "rendered_truth.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// One rendered trial: a sample scene, changed.
struct Trial {
  std::string table;  // "whole", "half", "conditions"
  std::string cell;   // the row it is summarised into
  std::string scene;  // sample_videos/<scene>.json
  int seed = 1;
  double offset_frames = 0.0;  // cam2's true offset, in cam1 frames (or fields)
  std::function<void(json*)> change = nullptr;
  std::string run_options;
};

struct Outcome {
  bool ran = false;
  std::string failure;
  bool determined = false;
  int calibration_points = 0, fields = 0, cameras = 0;
  double dlt_error_m = NAN, rms_distance_m = NAN, landmark_rms_m = NAN, pixel_noise_px = NAN;
  double true_offset_s = NAN, offset_s = NAN, error_s = NAN, bound_s = NAN, ci_low_s = NAN, ci_high_s = NAN;
  double bound_free_s = NAN;  // with the calibration free
  // The estimated line times (--line-time free): the largest error, in % of
  // the true line time, and whether every 95% interval covers the truth (-1:
  // none estimated).
  double line_time_error_pct = NAN;
  int line_time_covered = -1;
  // The calibration-free bound on the estimated line times, % of the true
  // one (the largest over the cameras).
  double line_time_bound_pct = NAN;
  double seconds = 0.0;
};

json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

int Shell(const std::string& cmd) {
  const int raw = std::system(cmd.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

std::string LastLine(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The medians of each camera's detections of the control points, by name.
std::vector<std::map<std::string, Eigen::Vector2d>> ControlMedians(const fs::path& run, int cameras) {
  std::vector<std::map<std::string, Eigen::Vector2d>> medians(cameras);
  for (int c = 0; c < cameras; ++c) {
    std::vector<dltsync::DigitisedRow> rows;
    std::string error;
    if (!dltsync::ReadUvCsv((run / ("cam" + std::to_string(c + 1) + "_uv.csv")).string(), {}, &rows, &error)) return {};
    std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> seen;
    for (const auto& r : rows) seen[r.marker].first.push_back(r.u_px), seen[r.marker].second.push_back(r.v_px);
    for (const auto& [name, uv] : seen) medians[c][name] = {Median(uv.first), Median(uv.second)};
  }
  return medians;
}

// The paper's DLT error from run's outputs: each control point at the median
// of its detections in every camera, reconstructed with run's DLTs.
dltsync::DltErrorReport DltError(const fs::path& dir, const fs::path& run, int cameras) {
  std::vector<dltsync::Dlt> dlts;
  dltsync::CalibrationObject object;
  std::string error;
  if (!dltsync::ReadDltCsv((run / "dlt.csv").string(), &dlts, &error) ||
      !dltsync::ReadObjectJson((dir / "object.json").string(), &object, &error))
    return {};
  const auto medians = ControlMedians(run, cameras);
  if (medians.empty()) return {};
  std::vector<std::vector<dltsync::ControlPointObservation>> observations(cameras);
  for (int c = 0; c < cameras; ++c)
    for (const auto& p : object.points)
      if (const auto it = medians[c].find(p.name); it != medians[c].end())
        observations[c].push_back({p.name, p.xyz, it->second});
  return dltsync::ComputeDltError(dlts, observations);
}

// The calibration as the bound's unknowns: the control points each camera
// saw, at the RMS error (per coordinate) of their medians against the true
// image positions. False without them.
bool BoundCalibrationOf(const json& truth, const fs::path& dir, const fs::path& run,
                        dltsync::BoundCalibration* calibration) {
  const int nc = static_cast<int>(truth["cameras"].size());
  dltsync::CalibrationObject object;
  std::string error;
  if (!dltsync::ReadObjectJson((dir / "object.json").string(), &object, &error)) return false;
  const auto medians = ControlMedians(run, nc);
  if (medians.empty()) return false;
  calibration->control_points.assign(nc, {});
  calibration->control_sigma_px.assign(nc, 0.0);
  for (int c = 0; c < nc; ++c) {
    const json& true_uv = truth["cameras"][c]["object_uv"];
    double sum_sq = 0.0;
    for (const auto& p : object.points) {
      const auto it = medians[c].find(p.name);
      if (it == medians[c].end() || !true_uv.contains(p.name)) continue;
      const Eigen::Vector2d truth_uv(true_uv[p.name][0].get<double>(), true_uv[p.name][1].get<double>());
      sum_sq += (it->second - truth_uv).squaredNorm();
      calibration->control_points[c].push_back(p.xyz);
    }
    if (calibration->control_points[c].empty()) return false;
    calibration->control_sigma_px[c] = std::sqrt(sum_sq / (2.0 * calibration->control_points[c].size()));
  }
  return true;
}

// The cameras whose line time `run_options` leaves free (--line-time free:
// all; free,0: the first), for the bounds of the same problem.
std::vector<bool> LineTimesFree(const std::string& run_options, int cameras) {
  const std::string flag = "--line-time ";
  const size_t at = run_options.find(flag);
  if (at == std::string::npos) return {};
  std::string value = run_options.substr(at + flag.size());
  value = value.substr(0, value.find(' '));
  std::vector<bool> free;
  std::stringstream fields(value);
  for (std::string field; std::getline(fields, field, ',');) free.push_back(field == "free");
  if (free.size() == 1) free.assign(cameras, free.front());
  return free;
}

// The pixel noise of each camera's digitised landmarks and the bounds for it
// (line_time_free: as BoundUnknowns').
void NoiseAndBound(const json& truth, const fs::path& dir, const fs::path& run, const std::vector<bool>& line_time_free,
                   Outcome* out) {
  const int nc = static_cast<int>(truth["cameras"].size());
  std::vector<dltsync::Dlt> dlts(nc);
  std::vector<double> sigma(nc);
  std::map<std::string, dltsync::BoundTrack> tracks;
  double sum_sq_all = 0.0;
  long n_all = 0;
  for (int c = 0; c < nc; ++c) {
    const json& cam = truth["cameras"][c];
    for (int k = 0; k < 11; ++k) dlts[c].L[k] = cam["L"][k].get<double>();
    std::vector<dltsync::DigitisedRow> rows;
    std::string error;
    if (!dltsync::ReadUvCsv((run / ("cam" + std::to_string(c + 1) + "_uv.csv")).string(), {}, &rows, &error)) return;
    std::map<int, const json*> by_index;
    for (const auto& s : cam["samples"]) by_index[s["index"].get<int>()] = &s;
    double sum_sq = 0.0;
    long n = 0;
    for (const auto& r : rows) {
      const auto it = by_index.find(r.frame);
      if (it == by_index.end() || !(*it->second)["landmarks"].contains(r.marker)) continue;
      const json& truth_point = (*it->second)["landmarks"][r.marker];
      sum_sq += std::pow(r.u_px - truth_point["uv"][0].get<double>(), 2) +
                std::pow(r.v_px - truth_point["uv"][1].get<double>(), 2);
      n += 2;
      dltsync::BoundTrack& track = tracks[r.marker];
      track.seen_at_s.resize(nc);
      const double t = (*it->second)["true_time_s"].get<double>();
      if (c == 0) {
        const auto& x = truth_point["xyz"];
        track.ref_times_s.push_back(t);
        track.positions.emplace_back(x[0].get<double>(), x[1].get<double>(), x[2].get<double>());
      } else {
        track.seen_at_s[c].push_back(t);
      }
    }
    if (n == 0) return;
    sigma[c] = std::sqrt(sum_sq / n);
    sum_sq_all += sum_sq, n_all += n;
  }
  out->pixel_noise_px = std::sqrt(sum_sq_all / n_all);
  std::vector<dltsync::BoundTrack> list;
  for (auto& [name, track] : tracks) list.push_back(std::move(track));
  dltsync::BoundUnknowns unknowns;
  unknowns.line_time_free = line_time_free;
  out->bound_s = dltsync::OffsetCramerRaoBound(dlts, sigma, 0, list, unknowns).offset_sd_s[1];
  // With the calibration free: the true cameras in the model run fitted.
  std::vector<dltsync::Dlt> fitted;
  std::string error;
  unknowns.calibration.emplace();
  if (!dltsync::ReadDltCsv((run / "dlt.csv").string(), &fitted, &error) || static_cast<int>(fitted.size()) != nc ||
      !BoundCalibrationOf(truth, dir, run, &*unknowns.calibration))
    return;
  for (int c = 0; c < nc; ++c) dlts[c].distortion_terms = fitted[c].distortion_terms;
  const dltsync::OffsetBound free = dltsync::OffsetCramerRaoBound(dlts, sigma, 0, list, unknowns);
  if (!free.determined) return;
  out->bound_free_s = free.offset_sd_s[1];
  for (int c = 0; c < nc && c < static_cast<int>(line_time_free.size()); ++c) {
    const double true_s = truth["cameras"][c].value("line_time_s", 0.0);
    // fmax leaves out the NaN of "none yet".
    if (line_time_free[c] && true_s > 0.0)
      out->line_time_bound_pct = std::fmax(out->line_time_bound_pct, 100.0 * free.line_time_sd_s[c] / true_s);
  }
}

// The estimated line times against the rendered ones (truth.json).
void LineTimeErrors(const json& truth, const json& report, Outcome* out) {
  for (size_t c = 0; c < report["cameras"].size(); ++c) {
    const json& found = report["cameras"][c];
    const double true_s = truth["cameras"][c].value("line_time_s", 0.0);
    if (!found.value("line_time_estimated", false) || !(true_s > 0.0) || !found["line_time_s"].is_number()) continue;
    const double error_pct = 100.0 * std::abs(found["line_time_s"].get<double>() - true_s) / true_s;
    out->line_time_error_pct =
        std::isnan(out->line_time_error_pct) ? error_pct : std::max(out->line_time_error_pct, error_pct);
    const json& ci = found["line_time_ci95"];
    const bool covers =
        ci[0].is_number() && ci[1].is_number() && ci[0].get<double>() <= true_s && true_s <= ci[1].get<double>();
    out->line_time_covered = out->line_time_covered == 0 ? 0 : (covers ? 1 : 0);
  }
}

Outcome RunTrial(const Trial& trial, const fs::path& scenes, const fs::path& work, const std::string& dltsync,
                 int index) {
  Outcome out;
  const auto start = std::chrono::steady_clock::now();
  const fs::path dir = work / ("trial" + std::to_string(index));
  fs::remove_all(dir);
  fs::create_directories(dir);
  json scene = ReadJson(scenes / (trial.scene + ".json"));
  scene["seed"] = trial.seed;
  if (trial.change) trial.change(&scene);
  const json& cam1 = scene["cameras"][0];
  const bool interlaced = cam1.value("scan", "progressive") != "progressive";
  const double sample_period = 1.0 / cam1["fps"].get<double>() / (interlaced ? 2.0 : 1.0);
  scene["cameras"][1]["offset_s"] = trial.offset_frames * sample_period;
  std::ofstream(dir / "scene.json") << scene.dump(1);
  const fs::path log = dir / "log.txt";
  if (Shell(dltsync + " render " + (dir / "scene.json").string() + " --out " + (dir / "video").string() + " > " +
            log.string() + " 2>&1") != 0) {
    out.failure = "render: " + LastLine(log);
    return out;
  }
  const json truth = ReadJson(dir / "video" / "truth.json");
  out.cameras = static_cast<int>(truth["cameras"].size());
  std::string videos;
  for (int c = 0; c < out.cameras; ++c) {
    const std::string ext = scene["cameras"][c].value("codec", "h264") == "ffv1" ? ".mkv" : ".mp4";
    videos += (dir / "video" / ("cam" + std::to_string(c + 1) + ext)).string() + " ";
  }
  const fs::path run = dir / "run";
  const int code = Shell(dltsync + " run " + videos + "--object " + (dir / "video" / "object.json").string() +
                         " --out " + run.string() + " " + trial.run_options + " >> " + log.string() + " 2>&1");
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (code != 0 && !fs::exists(run / "report.json")) {
    out.failure = "run exit " + std::to_string(code) + ": " + LastLine(log);
    return out;
  }
  out.ran = true;
  const json report = ReadJson(run / "report.json");
  const json& truth_cam2 = truth["cameras"][1];
  out.true_offset_s = truth_cam2["offset_s"].get<double>() - truth["cameras"][0]["offset_s"].get<double>();
  const json& found = report["cameras"][1];
  out.determined = report.value("determined", false);
  out.offset_s = found["offset_s"].get<double>();
  out.error_s = out.offset_s - out.true_offset_s;
  out.ci_low_s = found["ci95_s"][0].get<double>(), out.ci_high_s = found["ci95_s"][1].get<double>();
  LineTimeErrors(truth, report, &out);
  out.fields = report.value("frames_used", 0);
  out.rms_distance_m = report.value("global_rms_distance", NAN);
  const dltsync::DltErrorReport dlt_error = DltError(dir / "video", run, out.cameras);
  out.calibration_points = dlt_error.points_used;
  out.dlt_error_m = dlt_error.points_used > 0 ? dlt_error.rms_error : NAN;
  int compared = 0;
  out.landmark_rms_m = dltsync::testing::LandmarkRms(truth, run / "points3d.csv", &compared);
  NoiseAndBound(truth, dir / "video", run, LineTimesFree(trial.run_options, out.cameras), &out);
  fs::remove_all(dir / "video");  // the videos are the bulk; the rest stays for inspection
  return out;
}

// The trials. Offsets are in fields (frames when progressive) of cam1.
std::vector<Trial> Trials(bool smoke) {
  std::vector<Trial> trials;
  const std::vector<std::pair<std::string, std::string>> activities = {
      {"vault", "vault"}, {"tumble", "tumble"}, {"giant_circles", "giant circles"}, {"rings", "rings"}};
  const double whole[] = {2.0, -3.0, 5.0}, half[] = {0.5, -1.5, 2.5};
  const int seeds = smoke ? 1 : 3;
  for (const auto& [scene, name] : activities)
    for (int i = 0; i < seeds; ++i) {
      trials.push_back({"whole", name, scene, 11 + i, whole[i], nullptr, ""});
      trials.push_back({"half", name, scene, 21 + i, half[i], nullptr, ""});
    }
  if (smoke) return trials;
  const auto each_camera = [](std::function<void(json&)> f) {
    return [f](json* s) {
      for (auto& c : (*s)["cameras"]) f(c);
    };
  };
  // Two trials a condition; the rolling shutters four (their line times
  // estimated are judged over more seeds and offsets).
  const double offsets[] = {0.3, -1.7, 1.1, -0.6};
  const auto cell = [&](const std::string& name, const std::string& scene, std::function<void(json*)> change,
                        const std::string& options = "", int count = 2) {
    for (int i = 0; i < count; ++i) trials.push_back({"conditions", name, scene, 31 + i, offsets[i], change, options});
  };
  cell("baseline: H.264 CRF 20, sensor noise 1.5, 2 ms exposure", "giant_circles", nullptr);
  cell("sensor noise 0.5 grey levels", "giant_circles", each_camera([](json& c) { c["noise_sigma"] = 0.5; }));
  cell("sensor noise 6 grey levels", "giant_circles", each_camera([](json& c) { c["noise_sigma"] = 6.0; }));
  cell("H.264 CRF 28", "giant_circles", each_camera([](json& c) { c["crf"] = 28; }));
  cell("H.264 CRF 35", "giant_circles", each_camera([](json& c) { c["crf"] = 35; }));
  cell("FFV1 lossless", "giant_circles", each_camera([](json& c) { c["codec"] = "ffv1"; }));
  cell("no motion blur (exposure 0)", "giant_circles", each_camera([](json& c) { c["exposure_s"] = 0.0; }));
  cell("motion blur, 10 ms exposure", "giant_circles", each_camera([](json& c) { c["exposure_s"] = 0.010; }));
  cell("interlaced, 25 frames/s = 50 fields/s (tff)", "giant_circles", each_camera([](json& c) {
         c["fps"] = 25;
         c["scan"] = "tff";
       }));
  // The same scene at 1080p, the cameras where they were: tags 1.5 times as
  // large (stop 46 measured the default's tag centres 0.066 px off at the
  // median there, against 0.045 at 720p, and --tag-centres model's 0.011).
  cell("1080p (1920x1080, focal length 1425 px)", "giant_circles", each_camera([](json& c) {
         c["size"] = {1920, 1080};
         c["focal_px"] = 1425.0;
       }));
  cell("lens distortion (k1 -0.22, k2 0.05), DLT 16 (--model auto)", "action_cam", nullptr, "--model auto", 4);
  cell("lens distortion (k1 -0.22, k2 0.05), DLT 16, calibration not refined (--refine-calibration off)", "action_cam",
       nullptr, "--model auto --refine-calibration off", 4);
  cell("lens distortion (k1 -0.22, k2 0.05), DLT 11", "action_cam", nullptr, "--model 11");
  cell("the same scene without distortion, DLT 11", "action_cam", each_camera([](json& c) {
         c["k1"] = 0.0;
         c["k2"] = 0.0;
       }));
  cell("3 cameras", "giant_circles", [](json* s) {
    json third = (*s)["cameras"][1];
    third["name"] = "cam3";
    third["position"] = {0.5, -8.0, 4.0};
    third["offset_s"] = -0.0311;
    (*s)["cameras"].push_back(third);
  });
  cell(
      "free rate (cam2's clock 200 ppm fast, --rate free)", "giant_circles",
      [](json* s) { (*s)["cameras"][1]["rate_ppm"] = 200; }, "--rate free");
  // Rolling shutters (core/rolling_shutter.h): line times of a 15 ms readout
  // at 50 frames/s and a 30 ms one at 30 frames/s over the 720 rows.
  const auto rolling = [](double readout_cam1_s, double readout_cam2_s, int fps) {
    return [=](json* s) {
      (*s)["cameras"][0]["line_time_s"] = readout_cam1_s / 720;
      (*s)["cameras"][1]["line_time_s"] = readout_cam2_s / 720;
      for (auto& c : (*s)["cameras"]) c["fps"] = fps;
    };
  };
  const std::string one_15 = "rolling shutter: cam1 read out over 15 ms, cam2 global; ";
  cell(one_15 + "line time ignored", "giant_circles", rolling(0.015, 0.0, 50), "", 4);
  cell(one_15 + "given (--line-time)", "giant_circles", rolling(0.015, 0.0, 50), "--line-time 2.0833333333e-05,0", 4);
  cell(one_15 + "estimated (--line-time free,0)", "giant_circles", rolling(0.015, 0.0, 50), "--line-time free,0", 4);
  cell(one_15 + "estimated, calibration not refined (--line-time free,0 --refine-calibration off)", "giant_circles",
       rolling(0.015, 0.0, 50), "--line-time free,0 --refine-calibration off", 4);
  const std::string both_30 = "rolling shutter: both read out over 30 ms, 30 frames/s; ";
  cell(both_30 + "line times ignored", "giant_circles", rolling(0.030, 0.030, 30), "", 4);
  cell(both_30 + "given (--line-time)", "giant_circles", rolling(0.030, 0.030, 30), "--line-time 4.1666666667e-05", 4);
  cell(both_30 + "estimated (--line-time free)", "giant_circles", rolling(0.030, 0.030, 30), "--line-time free", 4);
  cell(both_30 + "estimated, calibration not refined (--line-time free --refine-calibration off)", "giant_circles",
       rolling(0.030, 0.030, 30), "--line-time free --refine-calibration off", 4);
  // Fields keep their stamps; the rows of each are read out over 15 ms.
  const auto rolling_fields = [rolling](json* s) {
    rolling(0.015, 0.0, 25)(s);
    for (auto& c : (*s)["cameras"]) c["scan"] = "tff";
  };
  const std::string fields_15 = "rolling shutter: interlaced 25i, cam1 read out over 15 ms a field, cam2 global; ";
  cell(fields_15 + "given (--line-time)", "giant_circles", rolling_fields, "--line-time 2.0833333333e-05,0", 4);
  cell(fields_15 + "estimated (--line-time free,0)", "giant_circles", rolling_fields, "--line-time free,0", 4);
  return trials;
}

std::string Num(double x, const char* format) {
  if (!std::isfinite(x)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

// One summary row: the trials of a cell.
std::string SummaryRow(const std::string& name, const std::vector<const Outcome*>& cell) {
  int ran = 0, determined = 0;
  double points = 0, dlt = 0, fields = 0, r = 0, landmarks = 0, mean = 0, worst = 0, best = INFINITY, bound = 0,
         ratio = 0, bound_free = 0, ratio_free = 0;
  for (const Outcome* o : cell) {
    if (!o->ran) continue;
    ++ran;
    points += o->calibration_points, dlt += o->dlt_error_m, fields += o->fields, r += o->rms_distance_m;
    landmarks += o->landmark_rms_m;
    if (!o->determined) continue;
    ++determined;
    const double e = std::abs(o->error_s);
    mean += e, worst = std::max(worst, e), best = std::min(best, e);
    bound += o->bound_s, ratio += e / o->bound_s;
    bound_free += o->bound_free_s, ratio_free += e / o->bound_free_s;
  }
  std::string row = "| " + name + " | " + std::to_string(ran) + "/" + std::to_string(cell.size()) + " | ";
  if (ran == 0) return row + "failed | | | | | | | | | | | | |\n";
  const double d = std::max(determined, 1);
  row += Num(points / ran, "%.0f") + " | " + Num(dlt / ran, "%.4f") + " | " + Num(fields / ran, "%.0f") + " | " +
         Num(r / ran, "%.5f") + " | " + Num(landmarks / ran, "%.4f") + " | ";
  if (determined == 0) return row + "undetermined | | | | | | |\n";
  row += Num(1e3 * mean / d, "%.4f") + " | " + Num(1e3 * worst, "%.4f") + " | " + Num(1e3 * best, "%.4f") + " | " +
         Num(1e3 * bound / d, "%.4f") + " | " + Num(ratio / d, "%.1f") + " | " + Num(1e3 * bound_free / d, "%.4f") +
         " | " + Num(ratio_free / d, "%.1f") + " |";
  if (determined < ran) row += " (" + std::to_string(ran - determined) + " undetermined)";
  return row + "\n";
}

const char* kSummaryHeader =
    "| trials run | calibration points | DLT error (m) | fields | average RMS distance R (m) | landmark RMS (m) "
    "| mean abs sync error (ms) | max (ms) | min (ms) | mean bound (ms) | mean error / bound "
    "| mean bound, calibration free (ms) | mean error / that bound |\n"
    "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";

// One line of accuracy.csv split at commas outside quotes.
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (char c : line) {
    if (c == '"')
      quoted = !quoted;
    else if (c == ',' && !quoted)
      fields.emplace_back();
    else
      fields.back() += c;
  }
  return fields;
}

// The trials and outcomes of an earlier run, from its accuracy.csv.
bool ReadTrials(const std::string& path, std::vector<Trial>* trials, std::vector<Outcome>* outcomes) {
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return false;
  while (std::getline(in, line)) {
    const auto f = SplitCsv(line);
    // 21 fields before the bound with the calibration free was added, 22
    // before the line times' errors, 24 before their bound.
    if (f.size() != 21 && f.size() != 22 && f.size() != 24 && f.size() != 25) return false;
    const size_t free = f.size() >= 22 ? 1 : 0, line = f.size() == 25 ? 3 : f.size() == 24 ? 2 : 0;
    Trial t{f[0], f[1], f[2], std::stoi(f[3]), std::stod(f[5]), nullptr, ""};
    Outcome o;
    o.cameras = std::stoi(f[4]);
    o.true_offset_s = std::stod(f[6]), o.offset_s = std::stod(f[7]), o.error_s = std::stod(f[8]);
    o.ci_low_s = std::stod(f[9]), o.ci_high_s = std::stod(f[10]), o.determined = f[11] == "1";
    o.calibration_points = std::stoi(f[12]), o.dlt_error_m = std::stod(f[13]), o.fields = std::stoi(f[14]);
    o.rms_distance_m = std::stod(f[15]), o.landmark_rms_m = std::stod(f[16]), o.pixel_noise_px = std::stod(f[17]);
    o.bound_s = std::stod(f[18]), o.bound_free_s = free ? std::stod(f[19]) : NAN;
    if (line) o.line_time_error_pct = std::stod(f[20]), o.line_time_covered = std::stoi(f[21]);
    if (line == 3) o.line_time_bound_pct = std::stod(f[22]);
    o.seconds = std::stod(f[19 + free + line]), o.failure = f[20 + free + line], o.ran = o.failure.empty();
    trials->push_back(t);
    outcomes->push_back(o);
  }
  return !trials->empty();
}

}  // namespace

// accuracy.csv: a row a trial.
std::string CsvOf(const std::vector<Trial>& trials, const std::vector<Outcome>& outcomes) {
  std::ostringstream csv;
  csv << "table,cell,scene,seed,cameras,true_offset_fields,true_offset_s,offset_s,error_s,ci95_low_s,ci95_high_s,"
         "determined,calibration_points,dlt_error_m,fields,rms_distance_m,landmark_rms_m,pixel_noise_px,bound_s,"
         "bound_free_s,line_time_error_pct,line_time_covered,line_time_bound_pct,seconds,failure\n";
  for (size_t i = 0; i < trials.size(); ++i) {
    const Trial& t = trials[i];
    const Outcome& o = outcomes[i];
    char buf[1024];
    std::snprintf(buf, sizeof buf,
                  "%s,\"%s\",%s,%d,%d,%.2f,%.7f,%.7f,%.7f,%.7f,%.7f,%d,%d,%.6f,%d,%.7f,%.6f,%.4f,%.7f,%.7f,%.3f,%d,%."
                  "3f,%.1f,\"%s\"\n",
                  t.table.c_str(), t.cell.c_str(), t.scene.c_str(), t.seed, o.cameras, t.offset_frames, o.true_offset_s,
                  o.offset_s, o.error_s, o.ci_low_s, o.ci_high_s, o.determined ? 1 : 0, o.calibration_points,
                  o.dlt_error_m, o.fields, o.rms_distance_m, o.landmark_rms_m, o.pixel_noise_px, o.bound_s,
                  o.bound_free_s, o.line_time_error_pct, o.line_time_covered, o.line_time_bound_pct, o.seconds,
                  o.failure.c_str());
    csv << buf;
  }

  return csv.str();
}

// The cells whose line times were estimated: their errors and coverage.
void LineTimeTable(const std::vector<Trial>& trials, const std::vector<Outcome>& outcomes, std::ostringstream* md) {
  std::vector<std::string> cells;
  for (size_t i = 0; i < trials.size(); ++i)
    if (outcomes[i].line_time_covered >= 0 && std::find(cells.begin(), cells.end(), trials[i].cell) == cells.end())
      cells.push_back(trials[i].cell);
  if (cells.empty()) return;
  *md << "## Line times estimated (--line-time free)\n\nThe largest error of a trial's estimated line times, in % of "
         "the true one, whether their 95% intervals cover the truth, and the largest of their Cramer-Rao bounds with "
         "the calibration free (the problem's: `OffsetBound::line_time_sd_s`), in % of the true one.\n\n"
         "| condition | trials | mean error (%) | max error (%) | within 5% | intervals cover | mean bound, "
         "calibration free (%) | mean error / that bound |\n"
         "|---|---|---|---|---|---|---|---|\n";
  for (const std::string& c : cells) {
    int n = 0, within = 0, covered = 0;
    double sum = 0.0, worst = 0.0, bound = 0.0, ratio = 0.0;
    for (size_t i = 0; i < trials.size(); ++i) {
      const Outcome& o = outcomes[i];
      if (trials[i].cell != c || o.line_time_covered < 0) continue;
      ++n, sum += o.line_time_error_pct, worst = std::max(worst, o.line_time_error_pct);
      within += o.line_time_error_pct <= 5.0, covered += o.line_time_covered;
      bound += o.line_time_bound_pct, ratio += o.line_time_error_pct / o.line_time_bound_pct;
    }
    *md << "| " << c << " | " << n << " | " << Num(sum / n, "%.2f") << " | " << Num(worst, "%.2f") << " | " << within
        << "/" << n << " | " << covered << "/" << n << " | " << Num(bound / n, "%.2f") << " | "
        << Num(ratio / n, "%.1f") << " |\n";
  }
  *md << "\n";
}

// accuracy.md: the summary tables and every trial; minutes: the trials'.
std::string MarkdownOf(const std::vector<Trial>& trials, const std::vector<Outcome>& outcomes, double minutes,
                       bool smoke, const std::string& with, const std::string& out_dir) {
  std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
  std::ostringstream md;
  md << "# Accuracy of `dltsync run` on rendered sequences\n\n"
     << "Regenerate: `build/bench/accuracy_eval --out " << out_dir << (smoke ? " --smoke" : "")
     << (with.empty() ? "" : " --with \"" + with + "\"") << "` (" << trials.size() << " trials, "
     << Num(minutes, "%.1f") << " min on this machine, " << date << ").\n"
     << "Each trial renders a scene of `sample_videos/` (1280x720, 50 frames/s, H.264 CRF 20, 2 ms exposure unless "
        "the row says otherwise; the seed and cam2's offset changed) and runs `dltsync run` on the videos. "
        "Errors are cam2's offset found minus the truth; the bound is the Cramer-Rao lower bound on its standard "
        "deviation for the pixel noise the digitised landmarks showed, the true cameras and the true motion "
        "(`src/dltsync/sync/offset_bound.h`); the bound with the calibration free is that of the problem `run` solves: "
        "every camera's DLT unknown as well, fixed by the control points (at the error their detections' medians show "
        "against the truth) and by the moving markers themselves. `run` calibrates from the control points alone "
        "unless a DLT has distortion terms or a line time is free (`--refine-calibration auto`, the default) or "
        "`--refine-calibration on` is given, so there it stands above that bound by what the moving markers could "
        "add. "
        "In the rows whose line times are estimated (`--line-time free`), those line times are unknowns of both "
        "bounds. Every trial is a row of `accuracy.csv`.\n\n";
  const auto table = [&](const std::string& which, const std::string& title, const std::string& first_column) {
    std::vector<std::string> cells;
    for (const Trial& t : trials)
      if (t.table == which && std::find(cells.begin(), cells.end(), t.cell) == cells.end()) cells.push_back(t.cell);
    if (cells.empty()) return;
    md << "## " << title << "\n\n| " << first_column << " " << kSummaryHeader;
    std::vector<const Outcome*> all;
    for (const std::string& c : cells) {
      std::vector<const Outcome*> in_cell;
      for (size_t i = 0; i < trials.size(); ++i)
        if (trials[i].table == which && trials[i].cell == c)
          in_cell.push_back(&outcomes[i]), all.push_back(&outcomes[i]);
      md << SummaryRow(c, in_cell);
    }
    if (which != "conditions") md << SummaryRow("**all**", all);
    md << "\n";
  };
  table("whole", "Offsets of a whole number of fields (2, -3, 5)", "activity");
  table("half", "Offsets of a whole number and a half (0.5, -1.5, 2.5 fields = 10, -30, 50 ms)", "activity");
  table("conditions",
        "Conditions (giant circles or the wide-angle scene; offsets 0.3 and -1.7 fields, the rolling shutters' and the "
        "lens' also 1.1 and -0.6)",
        "condition");
  LineTimeTable(trials, outcomes, &md);
  md << "## Every trial\n\n| table | cell | seed | true offset (ms) | error (ms) | 95% interval covers | "
        "pixel noise (px) | bound (ms) | error / bound | bound, calibration free (ms) | error / that bound |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < trials.size(); ++i) {
    const Trial& t = trials[i];
    const Outcome& o = outcomes[i];
    md << "| " << t.table << " | " << t.cell << " | " << t.seed << " | ";
    if (!o.ran) {
      md << Num(1e3 * t.offset_frames * 0.02, "%+.2f") << " | failed: " << o.failure << " | | | | | | |\n";
      continue;
    }
    const bool covers = o.ci_low_s <= o.true_offset_s && o.true_offset_s <= o.ci_high_s;
    // An undetermined offset has no error to compare with a bound.
    const auto ratio = [&](double bound) { return o.determined ? Num(std::abs(o.error_s) / bound, "%.1f") : ""; };
    md << Num(1e3 * o.true_offset_s, "%+.2f") << " | "
       << (o.determined ? Num(1e3 * o.error_s, "%+.4f") : std::string("undetermined")) << " | "
       << (covers ? "yes" : "no") << " | " << Num(o.pixel_noise_px, "%.3f") << " | " << Num(1e3 * o.bound_s, "%.4f")
       << " | " << ratio(o.bound_s) << " | " << Num(1e3 * o.bound_free_s, "%.4f") << " | " << ratio(o.bound_free_s)
       << " |\n";
  }
  return md.str();
}

int main(int argc, char** argv) {
  CLI::App app{"accuracy of dltsync run on rendered sequences, against the truth and the Cramer-Rao bound"};
  std::string out_dir = "bench/results", work_dir = (fs::temp_directory_path() / "dltsync_accuracy").string();
  std::string dltsync = DLTSYNC_BINARY, scenes = DLTSYNC_SCENES_DIR;
  bool smoke = false;
  std::string only;
  app.add_option("--out", out_dir, "directory for accuracy.md and accuracy.csv")->capture_default_str();
  app.add_option("--work", work_dir, "directory for the trials' renderings and runs")->capture_default_str();
  app.add_option("--dltsync", dltsync, "the dltsync binary")->capture_default_str();
  app.add_option("--scenes", scenes, "the sample scenes")->capture_default_str();
  app.add_flag("--smoke", smoke, "one trial per activity and offset kind (about 3 min)");
  app.add_option("--only", only, "only the trials whose row name contains this text");
  std::string with;
  app.add_option("--with", with, "options added to every trial's run (a variant measured against the tables)");
  std::string tables_from;
  app.add_option("--tables-from", tables_from,
                 "write the tables from an earlier run's accuracy.csv instead of running the trials");
  CLI11_PARSE(app, argc, argv);

  std::vector<Trial> trials;
  std::vector<Outcome> outcomes;
  double minutes = 0.0;  // with --tables-from: the trials' own times, summed
  if (!tables_from.empty()) {
    if (!ReadTrials(tables_from, &trials, &outcomes)) {
      std::fprintf(stderr, "%s: not an accuracy.csv of this program\n", tables_from.c_str());
      return 1;
    }
    for (const Outcome& o : outcomes) minutes += o.seconds / 60.0;
  } else {
    trials = Trials(smoke);
    std::erase_if(trials, [&](const Trial& t) { return t.cell.find(only) == std::string::npos; });
    for (Trial& t : trials) t.run_options += " " + with;
  }
  if (trials.empty()) {
    std::fprintf(stderr, "no trial's row name contains \"%s\"\n", only.c_str());
    return 1;
  }
  const auto start = std::chrono::steady_clock::now();
  for (size_t i = outcomes.size(); i < trials.size(); ++i) {
    const Trial& t = trials[i];
    std::fprintf(stderr, "[%zu/%zu] %s, %s, seed %d, offset %+.2f fields ... ", i + 1, trials.size(), t.table.c_str(),
                 t.cell.c_str(), t.seed, t.offset_frames);
    outcomes.push_back(RunTrial(t, scenes, work_dir, dltsync, static_cast<int>(i)));
    const Outcome& o = outcomes.back();
    if (!o.ran)
      std::fprintf(stderr, "FAILED: %s\n", o.failure.c_str());
    else
      std::fprintf(stderr, "error %+.3f ms, bound %.3f ms, %.3f ms with the calibration free (%.0f s)\n",
                   1e3 * o.error_s, 1e3 * o.bound_s, 1e3 * o.bound_free_s, o.seconds);
  }
  if (tables_from.empty())
    minutes = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / 60.0;

  std::string error;
  fs::create_directories(out_dir);
  if (!dltsync::WriteFileAtomically((fs::path(out_dir) / "accuracy.csv").string(), CsvOf(trials, outcomes), &error) ||
      !dltsync::WriteFileAtomically((fs::path(out_dir) / "accuracy.md").string(),
                                    MarkdownOf(trials, outcomes, minutes, smoke, with, out_dir), &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  std::fprintf(stderr, "wrote %s/accuracy.md and accuracy.csv (%.1f min)\n", out_dir.c_str(), minutes);
  int failed = 0;
  for (const Outcome& o : outcomes) failed += !o.ran;
  return failed == 0 ? 0 : 2;
}
