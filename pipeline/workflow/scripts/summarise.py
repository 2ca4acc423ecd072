"""The session summary: summary.csv (one row per trial) and summary.html (a
self-contained page: each camera's offset across the session, flagged where
a trial breaks the camera's pattern, and a table linking each trial's
report). Called by the Snakefile's summary rule, or
by hand:

    summarise.py --trials-dir trials --csv summary.csv --html summary.html -- TRIAL...

Each trial folder holds status.json (how `dltsync run` ended) and, when it
succeeded, run/report.json. Offsets are in ms on the reference camera's
clock, as report.json has them in s.

Patterns, per non-reference camera, over the trials where its offset is
determined (judged in the manifest's order, which should be the session's):
- At zero, by check-genlock's own rule applied to the one camera: its 95%
  interval inside +/- the tolerance (genlocked), outside it (not), or
  straddling it (cannot tell). When more than half of the trials are
  genlocked, the camera is taken to be genlocked, and each trial whose
  interval lies outside the tolerance is flagged.
- Otherwise free-running: the offsets drift with the cameras' clocks. With
  at least 4 trials, a straight line in trial order is fitted (Theil-Sen:
  the median of the pairwise slopes, robust to the trials it must find), and
  a trial is flagged when it departs from the line by more than 5 robust
  standard deviations of the departures (1.4826 MAD) and by more than twice
  its own interval's half-width. Offsets that follow no line (cameras started
  by hand for each trial) have a wide MAD, and nothing is flagged."""
import argparse
import csv
import json
import math
import statistics
from pathlib import Path
from typing import NamedTuple

from summary_html import summary_page  # beside this file

KIND_GENLOCKED, KIND_FREE = "genlocked", "free-running"


class CameraPattern(NamedTuple):
    """One camera across the session."""
    kind: str    # KIND_GENLOCKED or KIND_FREE
    line: tuple  # (slope s a trial, intercept s) of the drift, or None
    flags: dict  # trial -> why it breaks the pattern
    points: dict  # trial -> (its report.json camera entry, tolerance_s), where determined


def load_trial(trials_dir, name):
    folder = Path(trials_dir) / name
    status = json.loads((folder / "status.json").read_text())
    report_path = folder / "run" / "report.json"
    report = json.loads(report_path.read_text()) if status.get("exit_status") == 0 and report_path.is_file() else None
    return {"trial": name, "status": status, "report": report}


def camera_offsets(trial):
    """name -> the camera's entry of report.json, for the non-reference cameras
    whose offset is determined (no note)."""
    report = trial["report"]
    if not report or not report.get("determined", False):
        return {}
    return {c["name"]: c for c in report["cameras"] if c["name"] != report["reference"] and not c.get("note")}


def genlock_state(camera, tolerance_s):
    lo, hi = camera["ci95_s"]
    if lo > tolerance_s or hi < -tolerance_s:
        return "not-genlocked"
    if lo >= -tolerance_s and hi <= tolerance_s:
        return "genlocked"
    return "cannot tell"


def theil_sen(xs, ys):
    slopes = [(ys[j] - ys[i]) / (xs[j] - xs[i]) for i in range(len(xs)) for j in range(i + 1, len(xs))]
    slope = statistics.median(slopes)
    return slope, statistics.median(y - slope * x for x, y in zip(xs, ys))


def camera_pattern(trials, camera_name):
    """The CameraPattern of one camera across the session."""
    points = []  # (index, trial name, camera entry, tolerance_s)
    for index, trial in enumerate(trials):
        entry = camera_offsets(trial).get(camera_name)
        if entry is not None:
            points.append((index, trial["trial"], entry, trial["report"]["tolerance_s"]))
    by_trial = {name: (e, tol) for _, name, e, tol in points}
    states = [genlock_state(e, tol) for _, _, e, tol in points]
    if points and states.count("genlocked") * 2 > len(points):
        flags = {name: f"breaks genlock: {e['offset_s'] * 1e3:+.3f} ms, outside +/-{tol * 1e3:.3f} ms"
                 for (_, name, e, tol), s in zip(points, states) if s == "not-genlocked"}
        return CameraPattern(KIND_GENLOCKED, None, flags, by_trial)
    if len(points) < 4:
        return CameraPattern(KIND_FREE, None, {}, by_trial)
    xs = [p[0] for p in points]
    ys = [p[2]["offset_s"] for p in points]
    slope, intercept = theil_sen(xs, ys)
    departures = [y - (intercept + slope * x) for x, y in zip(xs, ys)]
    scale = 1.4826 * statistics.median(abs(d) for d in departures)
    flags = {}
    for (x, name, e, _), d in zip(points, departures):
        half_width = (e["ci95_s"][1] - e["ci95_s"][0]) / 2
        if abs(d) > 5 * scale and abs(d) > 2 * half_width:
            flags[name] = f"off the session's drift by {d * 1e3:+.3f} ms"
    return CameraPattern(KIND_FREE, (slope, intercept), flags, by_trial)


def session_cameras(trials):
    names = []
    for t in trials:
        for c in (t["report"] or {}).get("cameras", []):
            if c["name"] != t["report"]["reference"] and c["name"] not in names:
                names.append(c["name"])
    return names


def number(value, scale=1.0, digits=4):
    return "" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value * scale:.{digits}f}"


def trial_row(trial, cameras, patterns):
    s, r = trial["status"], trial["report"]
    cal = s.get("calibration") or {}
    refinement = (r or {}).get("calibration_refinement", {})
    row = {
        "trial": trial["trial"],
        "exit_status": s.get("exit_status"),
        "message": s.get("message", ""),
        "verdict": r["genlock"] if r else "failed",
        "determined": "" if not r else str(r.get("determined", False)).lower(),
        "reference": r["reference"] if r else "",
        "frames_used": r["frames_used"] if r else "",
        "markers_used": r["markers_used"] if r else "",
        "R": number(r["global_rms_distance"], digits=6) if r else "",
        "dlt_error": number(cal.get("dlt_error"), digits=5),
        "dlt_error_points": cal.get("dlt_error_points", ""),
        "dlt_error_refined": number(refinement.get("dlt_error_after")) if refinement.get("used") else "",
        "units": cal.get("units", ""),
        "reprojection_rms_px": " ".join(f"{c['rms_reprojection_px']:.3f}" for c in cal.get("cameras", [])),
        "interval_includes": "; ".join((r or {}).get("interval_includes", [])),
        "wall_s": s.get("wall_s", ""),
        "report": f"trials/{trial['trial']}/run/report.html" if r else "",
    }
    entries = {c["name"]: c for c in (r or {}).get("cameras", [])}
    determined = camera_offsets(trial)
    for name in cameras:
        c = determined.get(name)
        row[f"{name}_offset_ms"] = number(c["offset_s"], 1e3) if c else ""
        row[f"{name}_ci95_low_ms"] = number(c["ci95_s"][0], 1e3) if c else ""
        row[f"{name}_ci95_high_ms"] = number(c["ci95_s"][1], 1e3) if c else ""
        row[f"{name}_rate"] = number(c["rate"], digits=8) if c else ""
        rate_ci = (c or {}).get("rate_ci95") or [None, None]
        row[f"{name}_rate_ci95_low"] = number(rate_ci[0], digits=8)
        row[f"{name}_rate_ci95_high"] = number(rate_ci[1], digits=8)
        row[f"{name}_note"] = entries.get(name, {}).get("note", "")
        row[f"{name}_flag"] = patterns[name].flags.get(trial["trial"], "")
    return row


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        writer.writeheader()
        writer.writerows(rows)


def main(trials_dir, csv_path, html_path, names):
    trials = [load_trial(trials_dir, n) for n in names]
    cameras = session_cameras(trials)
    patterns = {c: camera_pattern(trials, c) for c in cameras}
    rows = [trial_row(t, cameras, patterns) for t in trials]
    write_csv(csv_path, rows)
    Path(html_path).write_text(summary_page(trials, rows, cameras, patterns))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="a dltsync session's summary.csv and summary.html")
    parser.add_argument("--trials-dir", default="trials", help="the folder of the trials' folders")
    parser.add_argument("--csv", required=True)
    parser.add_argument("--html", required=True)
    parser.add_argument("trials", nargs="+", help="the trials, in session order")
    args = parser.parse_args()
    main(args.trials_dir, args.csv, args.html, args.trials)
