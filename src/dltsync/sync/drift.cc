#include "dltsync/sync/drift.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dltsync {
namespace {

// Whether window w pins camera c's offset (see "Does an offset move?").
bool Pins(const WindowOffsets& w, size_t c) {
  if (!w.ok) return false;
  const CameraSync& s = w.cameras[c];
  return s.is_reference || (s.note.empty() && s.ci95_s[1] - s.ci95_s[0] <= s.frame_period_s);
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
      within.push_back({(win.begin_s - m.offset_s) / m.rate - margin, (win.end_s - m.offset_s) / m.rate + margin});
    }
    const SyncResult r = FindOffsets(CamerasWithin(cameras, within), dlts, window_options);
    win.ok = r.ok;
    win.message = r.ok ? "" : r.message;
    win.cameras = r.cameras;
    report.windows.push_back(win);
  }
  // Does an offset move? Between two windows that pinned it, by more than
  // their intervals allow and more than the tolerance. A window pins a
  // camera's offset when it is determined and its interval is at most a
  // frame of that camera wide: a wider one cannot show a dropped or
  // repeated frame, and comes from motion that hardly moves in the window
  // (a gymnast standing after a vault, 2 markers over 45 frames: 11 ms,
  // interval -23 to +30 ms, the truth 40 ms and the other windows 39-40 ms).
  std::ostringstream os;
  os.precision(3);
  os << std::fixed;
  double worst_move_s = 0.0;
  std::string worst_camera;
  for (size_t c = 0; c < cameras.size(); ++c) {
    if (static_cast<int>(c) == ref) continue;
    for (size_t i = 0; i < report.windows.size(); ++i)
      for (size_t j = i + 1; j < report.windows.size(); ++j) {
        const auto& wi = report.windows[i];
        const auto& wj = report.windows[j];
        if (!Pins(wi, c) || !Pins(wj, c)) continue;
        const CameraSync& x = wi.cameras[c];
        const CameraSync& y = wj.cameras[c];
        const bool apart = x.ci95_s[1] < y.ci95_s[0] || y.ci95_s[1] < x.ci95_s[0];
        const double move = std::abs(x.offset_s - y.offset_s);
        if (apart && move > options.tolerance_s && move > worst_move_s) {
          worst_move_s = move;
          worst_camera = cameras.Extent(c).name;
        }
      }
  }
  os << "offset in " << num_windows << " windows:";
  for (const auto& w : report.windows) {
    os << " [" << w.begin_s << "-" << w.end_s << " s:";
    if (!w.ok) {
      os << " none]";
      continue;
    }
    for (size_t c = 0; c < w.cameras.size(); ++c)
      if (static_cast<int>(c) != ref)
        os << " " << w.cameras[c].name << " " << w.cameras[c].offset_s * 1e3 << " ms" << (Pins(w, c) ? "" : "?");
    os << "]";
  }
  report.moves = worst_move_s > 0.0;
  int pinned = 0;
  bool some_unpinned = false;
  for (const auto& w : report.windows) {
    bool all = w.ok;
    for (size_t c = 0; all && c < w.cameras.size(); ++c) all = Pins(w, c);
    pinned += all;
    some_unpinned = some_unpinned || (w.ok && !all);
  }
  if (some_unpinned)
    os << " (?: the window does not pin that offset: undetermined, or its interval wider than a frame)";
  if (report.moves)
    os << "; " << worst_camera << "'s offset moves by " << worst_move_s * 1e3
       << " ms along the recording: a drifting clock, or dropped or repeated fields";
  else if (pinned >= 2)
    os << "; steady";
  else
    os << "; too few windows pin the offset down to tell whether it moves";
  report.summary = os.str();
  return report;
}

}  // namespace dltsync
