#include "dltsync/sync/drift.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "dltsync/sync/line_fit.h"

namespace dltsync {
namespace {

// Whether window w pins camera c's offset (see "Does an offset move?").
bool Pins(const WindowOffsets& w, size_t c) {
  if (!w.ok) return false;
  const CameraSync& s = w.cameras[c];
  return s.is_reference || (s.note.empty() && s.ci95_s[1] - s.ci95_s[0] <= s.frame_period_s);
}

// The reference time camera c's offset in window w is local to: where its
// points pinned it (CameraSync::pinned_at_s), else the window's centre.
double WindowTime(const WindowOffsets& w, size_t c) {
  const double pinned = w.cameras[c].pinned_at_s;
  return std::isfinite(pinned) ? pinned : 0.5 * (w.begin_s + w.end_s);
}

// Eq. (1): the local offset that mapping m gives at reference time t.
double LocalOffset(const ClockMapping& m, double t_s) { return t_s * (1.0 - 1.0 / m.rate) + m.offset_s / m.rate; }

// Does an offset move? Between two windows that pinned it, by more than
// their intervals allow and more than the tolerance, once eq. (1) at the
// whole answer's mapping is taken off. A window pins a camera's offset when
// it is determined and its interval is at most a frame of that camera wide:
// a wider one cannot show a dropped or repeated frame, and comes from motion
// that hardly moves in the window (a gymnast standing after a vault, 2
// markers over 45 frames: 11 ms, interval -23 to +30 ms, the truth 40 ms and
// the other windows 39-40 ms). *camera: the one that moves most.
double WorstMove(const SyncResult& whole, const DriftReport& report, double tolerance_s, std::string* camera) {
  double worst_s = 0.0;
  for (size_t c = 0; c < whole.cameras.size(); ++c) {
    if (static_cast<int>(c) == whole.reference) continue;
    const auto residual = [&](const WindowOffsets& w, double x) {
      return x - LocalOffset(whole.cameras[c], WindowTime(w, c));
    };
    for (size_t i = 0; i < report.windows.size(); ++i)
      for (size_t j = i + 1; j < report.windows.size(); ++j) {
        const auto& wi = report.windows[i];
        const auto& wj = report.windows[j];
        if (!Pins(wi, c) || !Pins(wj, c)) continue;
        const CameraSync& x = wi.cameras[c];
        const CameraSync& y = wj.cameras[c];
        const bool apart = residual(wi, x.ci95_s[1]) < residual(wj, y.ci95_s[0]) ||
                           residual(wj, y.ci95_s[1]) < residual(wi, x.ci95_s[0]);
        const double move = std::abs(residual(wi, x.offset_s) - residual(wj, y.offset_s));
        if (apart && move > tolerance_s && move > worst_s) {
          worst_s = move;
          *camera = whole.cameras[c].name;
        }
      }
  }
  return worst_s;
}

// Up to this many windows the summary lists each; beyond, each camera's
// range over them.
constexpr size_t kListedWindows = 6;

void ListWindows(const DriftReport& report, int ref, std::ostringstream* os) {
  for (const auto& w : report.windows) {
    *os << " [" << w.begin_s << "-" << w.end_s << " s:";
    if (!w.ok) {
      *os << " none]";
      continue;
    }
    for (size_t c = 0; c < w.cameras.size(); ++c)
      if (static_cast<int>(c) != ref)
        *os << " " << w.cameras[c].name << " " << w.cameras[c].offset_s * 1e3 << " ms" << (Pins(w, c) ? "" : "?");
    *os << "]";
  }
}

void SummariseWindows(const SyncResult& whole, const DriftReport& report, std::ostringstream* os) {
  bool first = true;
  for (size_t c = 0; c < whole.cameras.size(); ++c) {
    if (static_cast<int>(c) == whole.reference) continue;
    int pinning = 0;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& w : report.windows)
      if (Pins(w, c)) {
        ++pinning;
        const double r = w.cameras[c].offset_s - LocalOffset(whole.cameras[c], WindowTime(w, c));
        lo = std::min(lo, r), hi = std::max(hi, r);
      }
    *os << (first ? " " : "; ") << whole.cameras[c].name << ": " << pinning << " pin it";
    if (pinning > 0) *os << ", " << lo * 1e3 << " to " << hi * 1e3 << " ms from its clock";
    first = false;
  }
}

}  // namespace

DriftReport OffsetsInWindows(const CameraSource& cameras, const std::vector<Dlt>& dlts, const SyncResult& whole,
                             const SyncOptions& options, int num_windows) {
  DriftReport report;
  const int ref = whole.reference;
  const double a = cameras.Extent(ref).first_time_s, b = cameras.Extent(ref).last_time_s;
  const double span = (b - a) / num_windows;
  SyncOptions window_options = options;
  window_options.max_offset_s = std::numeric_limits<double>::infinity();
  window_options.spline_cache = nullptr;  // a window's tracks are its own: nothing to share
  window_options.free_rate = false;       // a window's offset is the local one (eq. 1)
  // The line times are the camera's, not the window's: the whole answer's.
  window_options.line_time_s.clear();
  for (const CameraSync& cs : whole.cameras) window_options.line_time_s.push_back(cs.line_time_s);
  for (int w = 0; w < num_windows; ++w) {
    WindowOffsets win;
    win.begin_s = a + w * span;
    win.end_s = a + (w + 1) * span;
    std::vector<TimeInterval> within;
    for (size_t c = 0; c < cameras.size(); ++c) {
      const CameraSync& m = whole.cameras[c];
      const double margin = 2 * m.frame_period_s;
      within.push_back({m.ToCamera(win.begin_s) - margin, m.ToCamera(win.end_s) + margin});
    }
    const SyncResult r = FindOffsets(CamerasWithin(cameras, within), dlts, window_options);
    win.ok = r.ok;
    win.message = r.ok ? "" : r.message;
    win.cameras = r.cameras;
    report.windows.push_back(win);
  }
  DescribeDrift(whole, options.tolerance_s, &report);
  return report;
}

void DescribeDrift(const SyncResult& whole, double tolerance_s, DriftReport* report) {
  const int ref = whole.reference;
  std::ostringstream os;
  os.precision(3);
  os << std::fixed;
  std::string worst_camera;
  const double worst_move_s = WorstMove(whole, *report, tolerance_s, &worst_camera);
  os << "offset in " << report->windows.size() << " windows:";
  if (report->windows.size() <= kListedWindows)
    ListWindows(*report, ref, &os);
  else
    SummariseWindows(whole, *report, &os);
  report->moves = worst_move_s > 0.0;
  int pinned = 0;
  bool some_unpinned = false;
  for (const auto& w : report->windows) {
    bool all = w.ok;
    for (size_t c = 0; all && c < w.cameras.size(); ++c) all = Pins(w, c);
    pinned += all;
    some_unpinned = some_unpinned || (w.ok && !all);
  }
  if (some_unpinned && report->windows.size() <= kListedWindows)
    os << " (?: the window does not pin that offset: undetermined, or its interval wider than a frame)";
  if (report->moves)
    os << "; " << worst_camera << "'s offset moves by " << worst_move_s * 1e3
       << " ms along the recording: a drifting clock, or dropped or repeated fields";
  else if (pinned >= 2)
    os << "; steady";
  else
    os << "; too few windows pin the offset down to tell whether it moves";
  report->summary = os.str();
}

namespace {

// Student's t quantile for 97.5% with dof degrees of freedom (Cornish-Fisher
// expansion about the normal's 1.96; within 1% for dof >= 3).
double T975(int dof) {
  const double z = 1.959964, v = dof;
  if (dof <= 0) return z;
  if (dof == 1) return 12.706;
  if (dof == 2) return 4.303;
  const double z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z;
  return z + (z3 + z) / (4 * v) + (5 * z5 + 16 * z3 + 3 * z) / (96 * v * v) +
         (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / (384 * v * v * v);
}

}  // namespace

WindowClock FitClock(const DriftReport& report, int camera, bool free_rate) {
  WindowClock clock;
  std::vector<double> t, y, sigma, period;
  for (const WindowOffsets& w : report.windows)
    if (Pins(w, camera) && !w.cameras[camera].is_reference) {
      const CameraSync& s = w.cameras[camera];
      t.push_back(WindowTime(w, camera));
      y.push_back(s.offset_s);
      sigma.push_back(std::max((s.ci95_s[1] - s.ci95_s[0]) / (2 * 1.959964), 1e-9));
      period.push_back(s.frame_period_s);
    }
  LineFit fit;
  double t0 = 0.0, scale = 1.0;
  for (;;) {
    if (static_cast<int>(t.size()) < kMinClockWindows) return clock;
    t0 = 0.0;
    for (double x : t) t0 += x / t.size();
    fit = FitLine(t, y, sigma, t0, free_rate);
    scale = fit.dof > 0 ? std::max(1.0, std::sqrt(fit.chi2 / fit.dof)) : 1.0;
    // The outlier is judged by a scale that it cannot inflate: the median
    // of the normalised residuals (1.4826 MAD).
    std::vector<double> normalised;
    for (size_t i = 0; i < t.size(); ++i)
      normalised.push_back(std::abs(y[i] - fit.intercept - fit.slope * (t[i] - t0)) / sigma[i]);
    std::vector<double> sorted = normalised;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double robust_scale = std::max(1.0, 1.4826 * sorted[sorted.size() / 2]);
    size_t worst = 0;
    double worst_sigmas = 0.0;
    for (size_t i = 0; i < t.size(); ++i)
      if (normalised[i] * sigma[i] > 0.5 * period[i] && normalised[i] / robust_scale > worst_sigmas)
        worst = i, worst_sigmas = normalised[i] / robust_scale;
    if (worst_sigmas <= kClockOutlierSigmas) break;
    for (auto* v : {&t, &y, &sigma, &period}) v->erase(v->begin() + worst);
    ++clock.left_out;
  }
  // Eq. (1) at t0: intercept = t0 (1 - 1/rate) + offset / rate and slope =
  // 1 - 1/rate, so rate = 1 / (1 - slope), offset = (intercept - slope t0)
  // rate; J maps the fit's covariance onto (offset, rate).
  const double s = fit.slope, q = 1.0 / (1.0 - s);
  clock.rate = q;
  clock.offset_s = (fit.intercept - s * t0) * q;
  Eigen::Matrix2d j;
  j << q, (fit.intercept - t0) * q * q, 0.0, q * q;
  const Eigen::Matrix2d cov = j * fit.covariance * j.transpose();
  const double k = scale > 1.0 ? T975(fit.dof) * scale : 1.959964;
  const double offset_half = k * std::sqrt(cov(0, 0)), rate_half = k * std::sqrt(cov(1, 1));
  clock.offset_ci95_s[0] = clock.offset_s - offset_half;
  clock.offset_ci95_s[1] = clock.offset_s + offset_half;
  clock.rate_ci95[0] = clock.rate - rate_half;
  clock.rate_ci95[1] = clock.rate + rate_half;
  clock.windows = static_cast<int>(t.size());
  clock.scatter = scale;
  clock.ok = true;
  return clock;
}

bool PlausibleClockRate(double rate) { return std::abs(rate - 1.0) <= kMaxClockDrift; }

std::string ImplausibleClockNote(double rate) {
  std::ostringstream os;
  os.precision(1);
  os << std::fixed << "the windows' offsets follow a clock at " << std::showpos << (rate - 1.0) * 1e6 << std::noshowpos
     << " ppm, beyond any camera clock (" << kMaxClockDrift * 100
     << "%): the windows are likely pinned at different repeats of the movement (or the file's frame rate is wrong); "
        "narrow --max-offset to the offset you expect";
  return os.str();
}

}  // namespace dltsync
