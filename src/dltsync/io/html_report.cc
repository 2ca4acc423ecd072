#include "dltsync/io/html_report.h"

#include <nlohmann/json.hpp>

namespace dltsync {
namespace {

const char* kTemplate = R"HTML(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>dltsync report</title>
<style>
body { font: 14px/1.4 system-ui, sans-serif; margin: 2em; color: #222; max-width: 1100px; }
h1 { font-size: 1.4em; } h2 { font-size: 1.1em; margin-top: 2em; }
.verdict { font-size: 1.2em; padding: .5em 1em; display: inline-block; border-radius: 4px; }
.genlocked { background: #d8f0d8; } .not-genlocked { background: #f6d6d6; } .undetermined { background: #f3ecc8; }
table { border-collapse: collapse; } td, th { padding: 2px 10px; border-bottom: 1px solid #ddd; text-align: right; }
th { text-align: left; } svg { background: #fafafa; border: 1px solid #ddd; }
.note { color: #8a5a00; }
</style></head>
<body data-status="loading">
<h1>dltsync: synchronisation report</h1>
<div id="summary"></div>
<h2>Residual R against offset</h2><div id="curves"></div>
<h2>Markers: RMS distance from their planes</h2><div id="markers"></div>
<h2>DLT calibration: reprojection error per control point</h2><div id="calibration"></div>
<h2>Trajectories</h2><div id="trajectories"></div>
<script id="data" type="application/json">@DATA@</script>
<script>
"use strict";
const NS = "http://www.w3.org/2000/svg";
function el(tag, attrs, parent) {
  const e = document.createElementNS(NS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}
function text(parent, x, y, s, anchor) {
  const t = el("text", {x: x, y: y, "font-size": 11, "text-anchor": anchor || "start"}, parent);
  t.textContent = s;
  return t;
}
function plot(container, series, opts) {
  const W = opts.width || 700, H = opts.height || 300, L = 60, R = 15, T = 15, B = 35;
  const svg = el("svg", {width: W, height: H, viewBox: "0 0 " + W + " " + H});
  container.appendChild(svg);
  let xs = [], ys = [];
  for (const s of series) for (const p of s.points) { xs.push(p[0]); ys.push(p[1]); }
  if (opts.xrange) xs = opts.xrange; if (opts.yrange) ys = ys.concat(opts.yrange);
  let x0 = Math.min(...xs), x1 = Math.max(...xs), y0 = Math.min(...ys), y1 = Math.max(...ys);
  if (opts.equal) { const c = (y0 + y1) / 2, hw = Math.max(x1 - x0, y1 - y0) / 2 * (H - T - B) / (W - L - R);
    const h = Math.max((y1 - y0) / 2, hw); y0 = c - h; y1 = c + h; }
  if (x1 === x0) { x0 -= 1; x1 += 1; } if (y1 === y0) { y0 -= 1; y1 += 1; }
  const sx = v => L + (v - x0) / (x1 - x0) * (W - L - R), sy = v => H - B - (v - y0) / (y1 - y0) * (H - T - B);
  el("line", {x1: L, y1: H - B, x2: W - R, y2: H - B, stroke: "#888"}, svg);
  el("line", {x1: L, y1: T, x2: L, y2: H - B, stroke: "#888"}, svg);
  for (let i = 0; i <= 4; ++i) {
    const xv = x0 + (x1 - x0) * i / 4, yv = y0 + (y1 - y0) * i / 4;
    text(svg, sx(xv), H - B + 14, (opts.xscale ? xv * opts.xscale : xv).toPrecision(3), "middle");
    text(svg, L - 4, sy(yv) + 4, yv.toPrecision(3), "end");
  }
  text(svg, (L + W - R) / 2, H - 5, opts.xlabel || "", "middle");
  text(svg, 5, T + 5, opts.ylabel || "");
  for (const band of opts.bands || [])
    el("rect", {x: sx(band[0]), y: T, width: Math.max(1, sx(band[1]) - sx(band[0])), height: H - T - B,
                fill: band[2], "fill-opacity": 0.35}, svg);
  for (const v of opts.vlines || []) el("line", {x1: sx(v[0]), y1: T, x2: sx(v[0]), y2: H - B, stroke: v[1]}, svg);
  for (const s of series) {
    if (s.dots) { for (const p of s.points) el("circle", {cx: sx(p[0]), cy: sy(p[1]), r: 2, fill: s.color}, svg); continue; }
    const d = s.points.map((p, i) => (i ? "L" : "M") + sx(p[0]).toFixed(1) + " " + sy(p[1]).toFixed(1)).join(" ");
    el("path", {d: d, fill: "none", stroke: s.color, "stroke-width": s.width || 1.5}, svg);
  }
  return svg;
}
function fmt(v, digits) { return (v === null || v === undefined) ? "n/a" : Number(v).toFixed(digits); }
function table(container, head, rows) {
  const t = document.createElement("table"), tr = t.insertRow();
  for (const h of head) { const th = document.createElement("th"); th.textContent = h; tr.appendChild(th); }
  for (const r of rows) { const row = t.insertRow(); for (const c of r) row.insertCell().textContent = c; }
  container.appendChild(t);
}
try {
  const data = JSON.parse(document.getElementById("data").textContent);
  const rep = data.report, units = data.units || "m";
  const s = document.getElementById("summary");
  const v = document.createElement("div");
  v.className = "verdict " + rep.genlock;
  v.id = "verdict";
  v.textContent = rep.genlock + ": " + rep.reason;
  s.appendChild(v);
  const rows = [];
  for (const c of rep.cameras) {
    if (c.name === rep.reference) { rows.push([c.name, "reference", "", "", "", ""]); continue; }
    rows.push([c.name, fmt(c.offset_s * 1e3, 3) + " ms", fmt(c.offset_frames, 4),
               "[" + fmt(c.ci95_s[0] * 1e3, 3) + ", " + fmt(c.ci95_s[1] * 1e3, 3) + "] ms", fmt(c.rate, 7),
               c.note || ""]);
  }
  table(s, ["camera", "offset", "frames", "95% interval", "rate", "note"], rows);
  const p = document.createElement("p");
  p.textContent = "R = " + fmt(rep.global_rms_distance, 5) + " " + units + " over " + rep.markers_used +
                  " markers and " + rep.frames_used + " reference frames; tolerance " + fmt(rep.tolerance_s * 1e3, 3) + " ms.";
  s.appendChild(p);
  const offset = document.createElement("span");
  offset.id = "offset-ms";
  offset.textContent = fmt(rep.offset_s * 1e3, 3);
  p.appendChild(document.createTextNode(" Offset of the second camera (ms): "));
  p.appendChild(offset);

  const curves = document.getElementById("curves");
  for (const c of rep.cameras) {
    if (c.name === rep.reference || !c.curve.length) continue;
    const h = document.createElement("h3"); h.textContent = c.name; curves.appendChild(h);
    plot(curves, [{points: c.curve, color: "#1f77b4"}], {xlabel: "offset (s), whole scan", ylabel: "R (" + units + ")",
         vlines: [[c.offset_s, "#d62728"]]});
    // Zoom on the minimum: the scan, and the fitted hyperbola.
    const w = Math.max(4 * c.frame_period_s, 3 * (c.ci95_s[1] - c.ci95_s[0]));
    const near = c.curve.filter(q => Math.abs(q[0] - c.offset_s) <= w);
    const hyp = [];
    for (let i = 0; i <= 200; ++i) { const t = c.offset_s - w + 2 * w * i / 200;
      hyp.push([t, Math.sqrt(c.sigma * c.sigma + c.k * c.k * (t - c.offset_s) * (t - c.offset_s))]); }
    plot(curves, [{points: hyp, color: "#2ca02c"}, {points: near, color: "#1f77b4", dots: true}],
         {xlabel: "offset (ms) near the minimum: scan (dots), hyperbola (line), 95% interval (band)", xscale: 1e3,
          ylabel: "R (" + units + ")", bands: [[c.ci95_s[0], c.ci95_s[1], "#ff7f0e"]], vlines: [[c.offset_s, "#d62728"]],
          xrange: [c.offset_s - w, c.offset_s + w]});
  }
  table(document.getElementById("markers"), ["marker", "label", "points", "RMS distance (" + units + ")"],
        (data.markers || []).map(m => [m.marker, m.label || "", m.points, fmt(m.rms_distance, 5)]));
  const cal = document.getElementById("calibration");
  for (const c of data.calibration || [])
    table(cal, [c.camera + ": control point", "error (px)"], c.points.map(q => [q.name, fmt(q.error_px, 3)]));
  const tr = document.getElementById("trajectories");
  const colors = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];
  const series_xz = [], series_xy = [];
  let i = 0;
  for (const m in data.trajectories || {}) {
    const pts = data.trajectories[m], color = colors[i++ % colors.length];
    series_xz.push({points: pts.map(q => [q[1], q[3]]), color: color, width: 1});
    series_xy.push({points: pts.map(q => [q[1], q[2]]), color: color, width: 1});
  }
  if (series_xz.length) {
    plot(tr, series_xz, {xlabel: "x (" + units + ")", ylabel: "z (" + units + ")", equal: true, height: 400});
    plot(tr, series_xy, {xlabel: "x (" + units + ")", ylabel: "y (" + units + ")", equal: true, height: 300});
  }
  document.body.dataset.status = "ok";
} catch (e) {
  document.body.dataset.status = "error: " + e.message;
}
</script></body></html>
)HTML";

nlohmann::json CalibrationJson(const std::vector<CameraCalibrationReport>& cameras) {
  nlohmann::json calibration = nlohmann::json::array();
  for (const CameraCalibrationReport& c : cameras) {
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& [name, error_px] : c.point_errors) pts.push_back({{"name", name}, {"error_px", error_px}});
    nlohmann::json models = nlohmann::json::array();
    for (const auto& m : c.models)
      models.push_back({{"parameters", m.parameters},
                        {"rms_reprojection_px", m.rms_reprojection_px},
                        {"rms_held_out_px", m.rms_held_out_px}});
    calibration.push_back({{"camera", c.camera},
                           {"parameters", c.parameters},
                           {"recommended", c.recommended},
                           {"models", models},
                           {"points", pts}});
  }
  return calibration;
}

nlohmann::json PageData(const RunReport& r) {
  nlohmann::json data = {{"report", ReportJson(r.sync, r.provenance)}, {"units", r.units}};
  data["calibration"] = CalibrationJson(r.calibration);
  nlohmann::json markers = nlohmann::json::array();
  for (const MarkerReport& m : r.markers)
    markers.push_back(
        {{"marker", m.marker}, {"label", m.label}, {"points", m.points}, {"rms_distance", m.rms_distance}});
  data["markers"] = markers;
  nlohmann::json trajectories = nlohmann::json::object();
  for (const auto& [marker, samples] : r.trajectories)
    for (const auto& s : samples) trajectories[marker].push_back({s[0], s[1], s[2], s[3]});
  data["trajectories"] = trajectories;
  return data;
}

}  // namespace

std::string FormatHtmlReport(const RunReport& report) {
  const nlohmann::json data = PageData(report);
  std::string page = kTemplate;
  // Inside <script>, "</" would end the element: escape it.
  std::string json = data.dump();
  for (size_t at = json.find("</"); at != std::string::npos; at = json.find("</", at + 2)) json.replace(at, 2, "<\\/");
  page.replace(page.find("@DATA@"), 6, json);
  return page;
}

}  // namespace dltsync
