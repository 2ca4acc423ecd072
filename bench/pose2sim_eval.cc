// The Pose2Sim balancing trial (tests/data/realdata/pose2sim, 4 cameras,
// hardware-synchronised, OpenPose BODY_25B keypoints at 60 Hz) shifted as a
// user's unsynchronised cameras would be: for every pair of its 4 cameras,
// the second one's first 3, 10 or 17 frames dropped and its clock restarted
// at 0, so that its true offset is +N/60 s (18 cases). Each case is synced by
// `dltsync sync` as a user runs it, twice: every row at weight 1
// (--weight-column none) and with the keypoints' likelihoods as weights.
//
// The bound: the Cramer-Rao bound (sync/offset_bound.h) of each case, for
// Gaussian pixel noise of the size the data show. The truth it needs is
// estimated from the data: each keypoint's 3D position from all 4 cameras at
// once (they are synchronised), smoothed in time by a GCV quintic spline per
// coordinate; the noise sigma_c of camera c is the RMS of its reprojection
// residuals against that truth, per coordinate, times sqrt(8/5) for the 3 of
// 8 coordinates the 4-camera point absorbs (and, robustly, 1.4826 MAD).
// The bound takes that noise as independent from frame to frame; OpenPose's
// is not (a keypoint misplaced in one frame is misplaced much the same in the
// next), so the table also gives the bound for the data's correlation: times
// sqrt(tau), tau = 1 + 2 sum_k rho_k the residuals' integrated
// autocorrelation (lags k until rho_k < 0.05), the factor by which
// correlation divides the number of independent samples.
//
// Writes OUT/pose2sim.md (the table) and prints it. With --with, every sync
// also takes those options (bench/results/pose2sim_refined.md: --with
// "--refine-calibration on", the DLTs refined with themselves as the prior,
// copied from OUT/pose2sim.md of such a run).
// Run: build/bench/pose2sim_eval --out bench/results   (about a minute)
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "dltsync/dlt/reconstruct.h"
#include "dltsync/io/atomic_file.h"
#include "dltsync/io/dlt_csv.h"
#include "dltsync/io/uv_csv.h"
#include "dltsync/spline/quintic_spline.h"
#include "dltsync/sync/offset_bound.h"

namespace fs = std::filesystem;
using dltsync::DigitisedRow;

namespace {

constexpr int kCameras = 4;
constexpr double kFps = 60.0;
const int kShifts[] = {3, 10, 17};

struct Case {
  int ref = 0, other = 0, shift = 0;
  double truth_s = 0.0;
  double offset_s[2] = {NAN, NAN};  // unweighted, weighted
  double ci_s[2][2] = {{NAN, NAN}, {NAN, NAN}};
  double bound_s = NAN, robust_bound_s = NAN, correlated_bound_s = NAN;
};

// Per camera: sigma (RMS, sqrt(8/5)), robust sigma (1.4826 MAD), and tau.
struct Noise {
  std::vector<double> sigma, robust, tau;
};

// marker -> frame -> row, per camera.
using Rows = std::map<std::string, std::map<int, DigitisedRow>>;

bool ReadCamera(const fs::path& path, Rows* rows, std::string* error) {
  dltsync::UvCsvOptions options;
  options.weight_column = "likelihood";
  std::vector<DigitisedRow> all;
  if (!dltsync::ReadUvCsv(path.string(), options, &all, error)) return false;
  for (const DigitisedRow& r : all) (*rows)[r.marker][r.frame] = r;
  return true;
}

// The camera's rows with its first `drop` frames left out and its clock
// restarted at the first frame kept; the weight column as `weight`.
void WriteShifted(const Rows& rows, int drop, const fs::path& path) {
  std::vector<DigitisedRow> out;
  for (const auto& [marker, frames] : rows)
    for (const auto& [frame, r] : frames)
      if (frame >= drop) {
        DigitisedRow s = r;
        s.frame -= drop;
        s.time_s = s.frame / kFps;
        out.push_back(s);
      }
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return a.frame != b.frame ? a.frame < b.frame : a.marker < b.marker; });
  std::ofstream(path) << dltsync::FormatUvCsv(out);
}

// Each keypoint's truth: reconstructed from every camera that sees it at a
// frame (3 or more), then smoothed per coordinate over its runs of
// consecutive frames (at least 8). marker -> frame -> position.
using Truth = std::map<std::string, std::map<int, Eigen::Vector3d>>;
Truth EstimateTruth(const std::vector<Rows>& cams, const std::vector<dltsync::Dlt>& dlts) {
  Truth raw, smooth;
  for (const auto& [marker, frames] : cams[0])
    for (const auto& [frame, unused] : frames) {
      std::vector<dltsync::CameraObservation> obs;
      for (int c = 0; c < kCameras; ++c) {
        const auto m = cams[c].find(marker);
        if (m == cams[c].end()) continue;
        const auto f = m->second.find(frame);
        if (f != m->second.end()) obs.push_back({&dlts[c], f->second.u_px, f->second.v_px, f->second.weight});
      }
      if (obs.size() < 3) continue;
      const dltsync::PointReconstruction r = dltsync::ReconstructPoint(obs);
      if (r.ok) raw[marker][frame] = r.point_in_world;
    }
  for (const auto& [marker, frames] : raw) {
    std::vector<std::pair<int, Eigen::Vector3d>> run;
    const auto flush = [&] {
      if (run.size() >= 8) {
        std::vector<double> t;
        for (const auto& [f, x] : run) t.push_back(f / kFps);
        std::vector<dltsync::QuinticSpline> fits;
        for (int d = 0; d < 3; ++d) {
          std::vector<double> y;
          for (const auto& [f, x] : run) y.push_back(x(d));
          if (auto fit = dltsync::QuinticSpline::Fit(t, y, {})) fits.push_back(std::move(*fit));
        }
        if (fits.size() == 3)
          for (const auto& [f, x] : run)
            smooth[marker][f] = {fits[0].Evaluate(f / kFps), fits[1].Evaluate(f / kFps), fits[2].Evaluate(f / kFps)};
      }
      run.clear();
    };
    for (const auto& [f, x] : frames) {
      if (!run.empty() && f != run.back().first + 1) flush();
      run.emplace_back(f, x);
    }
    flush();
  }
  return smooth;
}

// The integrated autocorrelation tau of residual series (each a run of
// consecutive frames of one keypoint's u or v residual).
double IntegratedAutocorrelation(const std::vector<std::vector<double>>& series) {
  double tau = 1.0, var = 0.0;
  long n = 0;
  for (const auto& s : series)
    for (double e : s) var += e * e, ++n;
  var /= n;
  for (size_t lag = 1; lag < 30; ++lag) {
    double sum = 0.0;
    long pairs = 0;
    for (const auto& s : series)
      for (size_t i = lag; i < s.size(); ++i) sum += s[i] * s[i - lag], ++pairs;
    const double rho = pairs ? sum / pairs / var : 0.0;
    if (rho < 0.05) break;
    tau += 2.0 * rho;
  }
  return tau;
}

// Each camera's noise per coordinate against the truth.
Noise EstimateNoise(const std::vector<Rows>& cams, const std::vector<dltsync::Dlt>& dlts, const Truth& truth) {
  Noise noise;
  for (int c = 0; c < kCameras; ++c) {
    std::vector<double> residuals;
    std::vector<std::vector<double>> series;
    for (const auto& [marker, frames] : cams[c]) {
      const auto m = truth.find(marker);
      if (m == truth.end()) continue;
      std::vector<double> u, v;
      int last = -2;
      for (const auto& [frame, r] : frames) {
        const auto x = m->second.find(frame);
        if (x == m->second.end()) continue;
        if (frame != last + 1 && !u.empty()) series.push_back(u), series.push_back(v), u.clear(), v.clear();
        last = frame;
        const Eigen::Vector2d e = dlts[c].Project(x->second) - Eigen::Vector2d(r.u_px, r.v_px);
        residuals.push_back(e.x());
        residuals.push_back(e.y());
        u.push_back(e.x());
        v.push_back(e.y());
      }
      if (!u.empty()) series.push_back(u), series.push_back(v);
    }
    double sum_sq = 0.0;
    for (double e : residuals) sum_sq += e * e;
    noise.sigma.push_back(std::sqrt(sum_sq / residuals.size() * 8.0 / 5.0));
    noise.tau.push_back(IntegratedAutocorrelation(series));
    for (double& e : residuals) e = std::abs(e);
    std::nth_element(residuals.begin(), residuals.begin() + residuals.size() / 2, residuals.end());
    noise.robust.push_back(1.4826 * residuals[residuals.size() / 2]);
  }
  return noise;
}

// The bound of one case: camera `other` sees each keypoint at its kept
// frames, the reference at all of its own.
double CaseBound(const Case& k, const std::vector<Rows>& cams, const std::vector<dltsync::Dlt>& dlts,
                 const Truth& truth, const std::vector<double>& sigma) {
  std::vector<dltsync::BoundTrack> tracks;
  for (const auto& [marker, positions] : truth) {
    dltsync::BoundTrack track;
    track.seen_at_s.resize(2);
    const auto ref = cams[k.ref].find(marker), other = cams[k.other].find(marker);
    if (ref == cams[k.ref].end() || other == cams[k.other].end()) continue;
    for (const auto& [frame, x] : positions)
      if (ref->second.count(frame)) {
        track.ref_times_s.push_back(frame / kFps);
        track.positions.push_back(x);
      }
    // Inside the truth's span only: the interpolation has nothing beyond it.
    for (const auto& [frame, r] : other->second)
      if (frame >= k.shift && positions.count(frame) && positions.count(frame + 1) && positions.count(frame - 1))
        track.seen_at_s[1].push_back(frame / kFps);
    if (track.ref_times_s.size() >= 4 && !track.seen_at_s[1].empty()) tracks.push_back(std::move(track));
  }
  const auto bound =
      dltsync::OffsetCramerRaoBound({dlts[k.ref], dlts[k.other]}, {sigma[k.ref], sigma[k.other]}, 0, tracks);
  return bound.determined ? bound.offset_sd_s[1] : INFINITY;
}

// dltsync sync on one case, weighted or not; false when it did not run.
bool SyncCase(const fs::path& dir, const std::string& with, Case* k, int weighted) {
  const std::string out = (dir / (weighted ? "weighted.json" : "unweighted.json")).string();
  const std::string cmd = std::string(DLTSYNC_BINARY) + " sync --dlt " + (dir / "dlt.csv").string() + " --uv " +
                          (dir / "ref.csv").string() + " --uv " + (dir / "other.csv").string() + " --out " + out +
                          (weighted ? "" : " --weight-column none") + " " + with + " > " + (dir / "log.txt").string() +
                          " 2>&1";
  if (std::system(cmd.c_str()) != 0) return false;
  std::ifstream in(out);
  const auto report = nlohmann::json::parse(in);
  const auto& cam = report["cameras"][1];
  k->offset_s[weighted] = cam["offset_s"].get<double>();
  for (int e = 0; e < 2; ++e)
    k->ci_s[weighted][e] = cam["ci95_s"][e].is_number() ? cam["ci95_s"][e].get<double>() : NAN;
  return true;
}

std::string Table(const std::vector<Case>& cases, const Noise& noise) {
  std::ostringstream md;
  char line[512];
  md << "| cameras | dropped frames | truth (ms) | unweighted error (ms) | covered | weighted error (ms) | covered | "
        "bound (ms) | robust-noise bound (ms) | bound, correlated noise (ms) "
        "|\n|---|---|---|---|---|---|---|---|---|---|\n";
  double sum[2] = {0, 0}, worst[2] = {0, 0}, bound_sum = 0, robust_sum = 0, correlated_sum = 0;
  int covered[2] = {0, 0};
  for (const Case& k : cases) {
    double err[2];
    bool in[2];
    for (int w = 0; w < 2; ++w) {
      err[w] = (k.offset_s[w] - k.truth_s) * 1e3;
      in[w] = k.ci_s[w][0] <= k.truth_s && k.truth_s <= k.ci_s[w][1];
      sum[w] += std::abs(err[w]);
      worst[w] = std::max(worst[w], std::abs(err[w]));
      covered[w] += in[w];
    }
    bound_sum += k.bound_s * 1e3;
    robust_sum += k.robust_bound_s * 1e3;
    correlated_sum += k.correlated_bound_s * 1e3;
    std::snprintf(line, sizeof line, "| cam%d-cam%d | %d | %+.1f | %+.2f | %s | %+.2f | %s | %.2f | %.2f | %.2f |\n",
                  k.ref + 1, k.other + 1, k.shift, k.truth_s * 1e3, err[0], in[0] ? "yes" : "no", err[1],
                  in[1] ? "yes" : "no", k.bound_s * 1e3, k.robust_bound_s * 1e3, k.correlated_bound_s * 1e3);
    md << line;
  }
  const double n = static_cast<double>(cases.size());
  std::snprintf(line, sizeof line,
                "\nMean |error|: %.2f ms unweighted, %.2f ms weighted; worst %.2f and %.2f ms; the interval covers "
                "the truth in %d and %d of %zu. Mean bound %.2f ms (robust noise %.2f ms; correlated noise %.2f ms): "
                "mean |error| / mean bound = %.1f unweighted, %.1f weighted; against the correlated-noise bound "
                "%.1f and %.1f.\n",
                sum[0] / n, sum[1] / n, worst[0], worst[1], covered[0], covered[1], cases.size(), bound_sum / n,
                robust_sum / n, correlated_sum / n, sum[0] / bound_sum, sum[1] / bound_sum, sum[0] / correlated_sum,
                sum[1] / correlated_sum);
  md << line << "\nPixel noise per coordinate against the 4-camera truth, RMS x sqrt(8/5) (1.4826 MAD; tau):";
  for (int c = 0; c < kCameras; ++c) {
    std::snprintf(line, sizeof line, " cam%d %.2f px (%.2f px; %.1f)%s", c + 1, noise.sigma[c], noise.robust[c],
                  noise.tau[c], c + 1 < kCameras ? "," : ".\n");
    md << line;
  }
  return md.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The 18 shifted cases of the Pose2Sim balancing trial, unweighted and weighted, against the bound"};
  std::string out_dir = "bench/results";
  std::string data = std::string(DLTSYNC_SOURCE_DIR) + "/tests/data/realdata/pose2sim/S00_BalancingTrial";
  app.add_option("--out", out_dir, "folder for pose2sim.md");
  app.add_option("--data", data, "the trial's folder");
  std::string with;
  app.add_option("--with", with, "more options for every dltsync sync (e.g. \"--refine-calibration on\")");
  CLI11_PARSE(app, argc, argv);
  std::string error;
  std::vector<Rows> cams(kCameras);
  std::vector<dltsync::Dlt> dlts;
  for (int c = 0; c < kCameras && error.empty(); ++c)
    ReadCamera(fs::path(data) / ("cam" + std::to_string(c + 1) + "_uv.csv"), &cams[c], &error);
  if (error.empty()) dltsync::ReadDltCsv((fs::path(data) / "dlt.csv").string(), &dlts, &error);
  if (!error.empty()) {
    std::fprintf(stderr, "pose2sim_eval: %s\n", error.c_str());
    return 1;
  }
  const Truth truth = EstimateTruth(cams, dlts);
  const Noise noise = EstimateNoise(cams, dlts, truth);
  const fs::path work = fs::temp_directory_path() / "dltsync_pose2sim_eval";
  std::vector<Case> cases;
  for (int a = 0; a < kCameras; ++a)
    for (int b = a + 1; b < kCameras; ++b)
      for (int shift : kShifts) {
        Case k{a, b, shift, shift / kFps};
        const fs::path dir =
            work / ("cam" + std::to_string(a + 1) + "_cam" + std::to_string(b + 1) + "_" + std::to_string(shift));
        fs::create_directories(dir);
        WriteShifted(cams[a], 0, dir / "ref.csv");
        WriteShifted(cams[b], shift, dir / "other.csv");
        std::ofstream(dir / "dlt.csv") << dltsync::FormatDltCsv({dlts[a], dlts[b]});
        for (int weighted = 0; weighted < 2; ++weighted)
          if (!SyncCase(dir, with, &k, weighted)) std::fprintf(stderr, "%s: sync failed (log.txt)\n", dir.c_str());
        k.bound_s = CaseBound(k, cams, dlts, truth, noise.sigma);
        k.robust_bound_s = CaseBound(k, cams, dlts, truth, noise.robust);
        k.correlated_bound_s = k.bound_s * std::sqrt(0.5 * (noise.tau[a] + noise.tau[b]));
        std::fprintf(stderr, "cam%d-cam%d, %d frames: %+.2f / %+.2f ms (truth %+.1f)\n", a + 1, b + 1, shift,
                     k.offset_s[0] * 1e3, k.offset_s[1] * 1e3, k.truth_s * 1e3);
        cases.push_back(k);
      }
  const std::string md =
      "# The Pose2Sim balancing trial, shifted: 18 cases\n\nMade by `build/bench/pose2sim_eval --out " + out_dir +
      (with.empty() ? "" : " --with \"" + with + "\"") + "` (bench/pose2sim_eval.cc says how).\n\n" +
      Table(cases, noise);
  std::printf("%s", md.c_str());
  if (!dltsync::WriteFileAtomically((fs::path(out_dir) / "pose2sim.md").string(), md, &error)) {
    std::fprintf(stderr, "pose2sim_eval: %s\n", error.c_str());
    return 1;
  }
  return 0;
}
