// report.html: one self-contained page (no network) showing a run: the R
// against offset curve of each camera with its fitted hyperbola
// R^2 = sigma^2 + k^2 (t - t0)^2, the offset and its 95% interval marked;
// the genlock verdict; per-marker RMS plane distances; the DLT reprojection
// errors per control point per camera; and the trajectories projected on the
// x-z and x-y planes. The data is embedded as JSON and drawn as SVG by the
// page's own script, which sets <body data-status="ok"> when it has drawn
// everything (or "error: ..." when it failed), so a headless browser can
// check it.
#pragma once

#include <string>

#include "dltsync/io/run_report.h"

namespace dltsync {

// The page of report (io/run_report.h); its data are embedded as
// {"report": <report.json's object>, "units", "calibration": [{"camera",
// "parameters", "recommended", "models", "points": [{"name", "error_px"}]}],
// "markers": [{"marker", "label", "points", "rms_distance"}],
// "trajectories": {marker: [[t, x, y, z], ...]}}.
std::string FormatHtmlReport(const RunReport& report);

}  // namespace dltsync
