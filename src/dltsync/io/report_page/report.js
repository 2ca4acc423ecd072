// report.html's script: draws the run embedded in <script id="data">
// (io/html_report.h gives its form) with three.js (the 3D view) and Chart.js
// (the plots), both inlined into the page. When everything is drawn it sets
// <body data-status="ok"> and data-view-pixels (how many pixels of the 3D
// view differ from its background), or data-status="error: ..." on any
// failure, so that a headless browser can check the page.
"use strict";

const COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf",
                 "#bcbd22", "#393b79", "#ad494a", "#637939", "#7b4173", "#3182bd", "#e6550d"];
const BACKGROUND = 0xfbfbfc;

function fmt(v, digits) { return v === null || v === undefined || !isFinite(v) ? "n/a" : Number(v).toFixed(digits); }
function ms(s, digits) { return fmt(s * 1e3, digits === undefined ? 3 : digits); }
function signedMs(s) { return (s >= 0 ? "+" : "") + ms(s) + " ms"; }
function node(tag, cls, text, parent) {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text !== undefined) e.textContent = text;
  if (parent) parent.appendChild(e);
  return e;
}
function table(container, head, rows) {
  const wrap = node("div", "scroll", undefined, container), t = node("table", "", undefined, wrap);
  const tr = t.insertRow();
  for (const h of head) node("th", "", h, tr);
  for (const r of rows) { const row = t.insertRow(); for (const c of r) row.insertCell().textContent = c; }
}
function chartBox(parent, cls) {
  const box = node("div", "chart" + (cls ? " " + cls : ""), undefined, parent);
  return node("canvas", "", undefined, box);
}
function axis(title, extra) { return Object.assign({type: "linear", title: {display: true, text: title}}, extra || {}); }
function lineChart(canvas, datasets, xTitle, yTitle, extra) {
  extra = extra || {};
  return new Chart(canvas, {
    type: "scatter",
    data: {datasets: datasets},
    options: {animation: false, responsive: true, maintainAspectRatio: false, parsing: false, normalized: true,
              scales: {x: axis(xTitle, extra.x), y: axis(yTitle, extra.y)},
              plugins: {legend: {display: datasets.length > 1 && datasets.length <= 20, labels: {boxWidth: 12}},
                        title: {display: !!extra.title, text: extra.title}}},
    plugins: extra.plugins || []
  });
}
// Shaded spans [x0, x1] (in the x axis's units) across the plot: the 95% interval.
function bandPlugin(spans, colour) {
  return {id: "bands", beforeDatasetsDraw(chart) {
    const {ctx, chartArea: a, scales: {x}} = chart;
    ctx.save();
    ctx.fillStyle = colour;
    for (const [x0, x1] of spans) {
      const p0 = x.getPixelForValue(x0), p1 = x.getPixelForValue(x1);
      ctx.fillRect(p0, a.top, Math.max(1, p1 - p0), a.bottom - a.top);
    }
    ctx.restore();
  }};
}
function series(label, points, colour, opts) {
  return Object.assign({label: label, data: points, borderColor: colour, backgroundColor: colour, showLine: true,
                        pointRadius: 0, borderWidth: 1.5}, opts || {});
}

// ---- The answer: the verdict, then each camera's offset or candidates.
// A rolling shutter's line time, given or estimated (with its interval, or
// why it is undetermined); nothing for a global shutter.
function lineTime(c, card) {
  if (!c.line_time_estimated && !c.line_time_s) return;
  const us = x => fmt(x * 1e6, 3);
  let text = "rolling shutter: line time " + us(c.line_time_s) + " µs a row";
  if (!c.line_time_estimated) text += " (given)";
  else if (c.line_time_note) text = "rolling shutter: line time undetermined (best fit " + us(c.line_time_s) +
                                    " µs a row): " + c.line_time_note;
  else if (c.line_time_ci95 && c.line_time_ci95[0] !== null)
    text += ", estimated, 95% interval [" + us(c.line_time_ci95[0]) + ", " + us(c.line_time_ci95[1]) + "] µs";
  else text += ", estimated; its interval could not be measured";
  node("div", "sub", text, card);
}
function cameraCard(c, rep, units, parent) {
  const card = node("div", "card", undefined, parent);
  node("div", "name", c.name, card);
  if (c.name === rep.reference) {
    node("div", "sub", "the reference clock", card);
    lineTime(c, card);
    return;
  }
  if (c.note) {
    node("div", "big", "undetermined", card);
    node("div", "note", c.note, card);
    if (c.candidates.length > 1) {
      node("div", "sub", "Minima that fit about as well (none is the answer):", card);
      const row = node("div", "candidates", undefined, card);
      for (const k of c.candidates)
        node("span", "candidate", signedMs(k.offset_s) + " · R " + k.R.toPrecision(4) + " " + units, row);
    }
    lineTime(c, card);
    return;
  }
  const big = node("div", "big", "", card);
  big.appendChild(document.createTextNode(signedMs(c.offset_s)));
  node("div", "sub", "= " + fmt(c.offset_frames, 4) + " of its frame periods (" + ms(c.frame_period_s) + " ms)", card);
  node("div", "sub", "95% interval [" + ms(c.ci95_s[0]) + ", " + ms(c.ci95_s[1]) + "] ms" +
       (c.calibration_sigma_s > 0 ? ", the calibration's share included" : ""), card);
  if (rep.provenance && rep.provenance.options && rep.provenance.options["--rate"] === "free") {
    const ppm = r => fmt((r - 1) * 1e6, 1);
    const ci = c.rate_ci95 && c.rate_ci95[0] !== null
                   ? ", 95% interval [" + ppm(c.rate_ci95[0]) + ", " + ppm(c.rate_ci95[1]) + "] ppm"
                   : "; its interval could not be measured";
    node("div", "sub", "rate " + c.rate.toFixed(7) + " (" + ppm(c.rate) + " ppm" + ci + ")", card);
  }
  lineTime(c, card);
}
function drawAnswer(data) {
  const rep = data.report, units = data.units || "m";
  const p = rep.provenance || {};
  document.getElementById("provenance").textContent = "dltsync " + (p.version || "") + " · " + (p.command || "");
  const v = document.getElementById("verdict");
  v.className = "verdict " + rep.genlock;
  v.textContent = rep.genlock + ": " + rep.reason;
  const cards = document.getElementById("cameras");
  for (const c of rep.cameras) cameraCard(c, rep, units, cards);
  const totals = document.getElementById("totals");
  totals.textContent = "R = " + fmt(rep.global_rms_distance * (units === "m" ? 1e3 : 1), units === "m" ? 3 : 5) + " " +
                       (units === "m" ? "mm" : units) + " over " + rep.markers_used + " markers and " + rep.frames_used +
                       " reference frames; genlock tolerance ±" + ms(rep.tolerance_s) + " ms." +
                       (rep.drift ? " Drift: " + rep.drift + "." : "");
  const first = rep.cameras.find(c => c.name !== rep.reference);
  if (rep.determined && first) {
    totals.appendChild(document.createTextNode(" Offset of " + first.name + " (ms): "));
    const offset = node("span", "", ms(rep.offset_s), totals);
    offset.id = "offset-ms";
  }
}

// ---- The R curves: the whole scan, and near the minimum the hyperbola.
function drawCurves(data) {
  const rep = data.report, units = data.units || "m", host = document.getElementById("curve-charts");
  for (const c of rep.cameras) {
    if (c.name === rep.reference || !c.curve.length) continue;
    const scan = c.curve.map(q => ({x: q[0] * 1e3, y: q[1]}));
    const marks = (c.note ? c.candidates : [{offset_s: c.offset_s, R: rep.global_rms_distance}])
                      .map(k => ({x: k.offset_s * 1e3, y: k.R}));
    lineChart(chartBox(host), [series("R, scan", scan, "#1f77b4"),
                               series(c.note ? "candidates" : "offset", marks, "#d62728",
                                      {showLine: false, pointRadius: 5, pointStyle: "crossRot", borderWidth: 2})],
              "offset of " + c.name + " (ms), whole scan", "R (" + units + ")", {title: c.name + ": the whole scan"});
    // No hyperbola where the clock was seeded from windows (sigma null): the
    // whole scan, at rate 1, does not show its minimum.
    if (c.note || c.sigma == null) continue;
    const w = Math.max(4 * c.frame_period_s, 3 * (c.ci95_s[1] - c.ci95_s[0]));
    const near = c.curve.filter(q => Math.abs(q[0] - c.offset_s) <= w).map(q => ({x: q[0] * 1e3, y: q[1]}));
    const hyperbola = [];
    for (let i = 0; i <= 200; ++i) {
      const t = -w + 2 * w * i / 200;
      hyperbola.push({x: (c.offset_s + t) * 1e3, y: Math.sqrt(c.sigma * c.sigma + c.k * c.k * t * t)});
    }
    lineChart(chartBox(host), [series("hyperbola R² = σ² + k²(t − t₀)²", hyperbola, "#2ca02c"),
                               series("scan", near, "#1f77b4", {showLine: false, pointRadius: 3})],
              "offset of " + c.name + " (ms)", "R (" + units + ")",
              {title: c.name + ": near the minimum, the 95% interval shaded",
               plugins: [bandPlugin([[c.ci95_s[0] * 1e3, c.ci95_s[1] * 1e3]], "rgba(255,127,14,0.3)")]});
  }
}

// ---- Residuals over time, calibration errors, the tables.
function isObjectPoint(data) {
  const names = new Set(data.geometry.object_points.map(p => p.name));
  return m => names.has(m);
}
function labelOf(data) {
  const labels = {};
  for (const m of data.markers) labels[m.marker] = m.label;
  return m => labels[m] ? labels[m] + " (" + m + ")" : m;
}
// A break (y NaN) where a marker was not seen for over three of its steps,
// so that the line does not join across the gap.
function withGaps(points) {
  if (points.length < 3) return points;
  const steps = points.slice(1).map((p, i) => p.x - points[i].x).sort((a, b) => a - b);
  const step = steps[steps.length >> 1], out = [points[0]];
  for (let i = 1; i < points.length; ++i) {
    if (points[i].x - points[i - 1].x > 3 * step) out.push({x: (points[i].x + points[i - 1].x) / 2, y: NaN});
    out.push(points[i]);
  }
  return out;
}
function drawResiduals(data) {
  const isObject = isObjectPoint(data), label = labelOf(data), sets = [];
  let i = 0;
  for (const m of Object.keys(data.trajectories)) {
    if (isObject(m)) continue;
    const pts = withGaps(data.trajectories[m].filter(q => q[4] !== null).map(q => ({x: q[0], y: q[4]})));
    sets.push(series(label(m), pts, COLOURS[i++ % COLOURS.length], {borderWidth: 1}));
  }
  lineChart(document.getElementById("residual-chart"), sets, "time on the reference clock (s)",
            "distance from the planes (" + (data.units || "m") + ")");
}
function drawCalibration(data) {
  const host = document.getElementById("calibration-charts");
  if (!data.calibration.length) { node("p", "hint", "The DLTs were given (--dlt): no calibration in this run.", host); return; }
  for (const c of data.calibration) {
    const box = node("div", "", undefined, host);
    new Chart(chartBox(box, "short"), {
      type: "bar",
      data: {labels: c.points.map(q => q.name),
             datasets: [{label: "error (px)", data: c.points.map(q => q.error_px), backgroundColor: "#4c78a8"}]},
      options: {animation: false, responsive: true, maintainAspectRatio: false,
                plugins: {legend: {display: false}, title: {display: true, text: c.camera + ": " + c.parameters +
                          "-parameter DLT, reprojection error per control point"}},
                scales: {y: {title: {display: true, text: "px"}}, x: {ticks: {autoSkip: true, maxRotation: 60}}}}
    });
    node("div", "hint", "Models fitted: " + c.models.map(m => m.parameters + " parameters: " +
         fmt(m.rms_reprojection_px, 3) + " px RMS, " + fmt(m.rms_held_out_px, 3) + " px held out").join("; ") +
         (c.recommended ? "; recommended by the held-out errors: " + c.recommended : ""), box);
  }
}
function drawTables(data) {
  const isObject = isObjectPoint(data), units = data.units || "m";
  const body = data.markers.filter(m => !isObject(m.marker)), object = data.markers.filter(m => isObject(m.marker));
  table(document.getElementById("body-markers"), ["marker", "label", "points", "RMS distance (" + units + ")"],
        body.map(m => [m.marker, m.label || "", m.points, fmt(m.rms_distance, 5)]));
  table(document.getElementById("object-markers"), ["point", "points", "RMS distance (" + units + ")"],
        object.map(m => [m.marker, m.points, fmt(m.rms_distance, 5)]));
}

// ---- The 3D view.
// Each marker's position at time t: its sample nearest before t, if it is
// within two of its steps (a marker not seen then is not drawn).
function positionAt(samples, t) {
  let lo = 0, hi = samples.length - 1;
  if (hi < 0 || t < samples[0][0] || t > samples[hi][0] + 1e-9) return null;
  while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (samples[mid][0] <= t) lo = mid; else hi = mid; }
  const s = samples[hi][0] <= t ? samples[hi] : samples[lo];
  const step = samples.length > 1 ? (samples[samples.length - 1][0] - samples[0][0]) / (samples.length - 1) : 1;
  return t - s[0] <= 2 * step ? s : null;
}
function sceneBounds(points) {
  const box = new THREE.Box3();
  for (const p of points) box.expandByPoint(new THREE.Vector3(p[0], p[1], p[2]));
  return box;
}
function textSprite(text, size) {
  const canvas = document.createElement("canvas");
  canvas.width = 256; canvas.height = 64;
  const ctx = canvas.getContext("2d");
  ctx.font = "28px system-ui, sans-serif"; ctx.fillStyle = "#333"; ctx.fillText(text, 4, 40);
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({map: new THREE.CanvasTexture(canvas), depthTest: false}));
  sprite.scale.set(size * 4, size, 1);
  return sprite;
}
function addCameras(scene, cameras, target, size) {
  for (const c of cameras) {
    const centre = new THREE.Vector3(...c.centre), dir = new THREE.Vector3(...c.axis).normalize();
    const cone = new THREE.Mesh(new THREE.ConeGeometry(size * 0.5, size, 4),
                                new THREE.MeshBasicMaterial({color: 0x444444, wireframe: true}));
    cone.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), dir.clone().negate());
    cone.position.copy(centre.clone().addScaledVector(dir, size / 2));
    scene.add(cone);
    const reach = Math.max(size, centre.distanceTo(target));
    const ray = new THREE.BufferGeometry().setFromPoints([centre, centre.clone().addScaledVector(dir, reach)]);
    scene.add(new THREE.Line(ray, new THREE.LineBasicMaterial({color: 0xaaaaaa})));
    const label = textSprite(c.camera, size * 0.35);
    label.position.copy(centre.clone().add(new THREE.Vector3(0, 0, size)));
    scene.add(label);
  }
}
function addObjectPoints(scene, points, size) {
  const geometry = new THREE.BufferGeometry().setFromPoints(points.map(p => new THREE.Vector3(...p.xyz)));
  scene.add(new THREE.Points(geometry, new THREE.PointsMaterial({color: 0x888888, size: size})));
}
function addTrails(scene, moving, colourOf) {
  for (const [m, samples] of moving) {
    const geometry = new THREE.BufferGeometry().setFromPoints(samples.map(s => new THREE.Vector3(s[1], s[2], s[3])));
    scene.add(new THREE.Line(geometry, new THREE.LineBasicMaterial({color: colourOf(m), transparent: true, opacity: 0.25})));
  }
}
// Turn around the target by dragging, zoom by the wheel: spherical
// coordinates (azimuth about z, elevation, distance), starting from the
// cameras' side. Returns a function that sets the distance.
function orbit(canvas, camera, target, azimuth, distance, redraw) {
  const view = {azimuth: azimuth, elevation: 0.35, distance: distance};
  const place = () => {
    const ce = Math.cos(view.elevation);
    camera.position.set(target.x + view.distance * ce * Math.cos(view.azimuth),
                        target.y + view.distance * ce * Math.sin(view.azimuth),
                        target.z + view.distance * Math.sin(view.elevation));
    camera.lookAt(target);
    redraw();
  };
  let drag = null;
  canvas.addEventListener("pointerdown", e => { drag = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener("pointerup", () => { drag = null; });
  canvas.addEventListener("pointermove", e => {
    if (!drag) return;
    view.azimuth -= (e.clientX - drag[0]) * 0.01;
    view.elevation = Math.max(-1.5, Math.min(1.5, view.elevation + (e.clientY - drag[1]) * 0.01));
    drag = [e.clientX, e.clientY];
    place();
  });
  canvas.addEventListener("wheel", e => { e.preventDefault(); view.distance *= Math.exp(e.deltaY * 0.001); place(); },
                          {passive: false});
  place();
  return d => { view.distance = d; place(); };
}
// The view's framing: the movement (the default), or the cameras too.
function framing(geometry, target, extent, setDistance) {
  let reach = extent;
  for (const c of geometry.cameras) reach = Math.max(reach, 2 * target.distanceTo(new THREE.Vector3(...c.centre)));
  const button = document.getElementById("frame"), near = 1.6 * extent, far = 1.3 * reach;
  let wide = false;
  button.disabled = !geometry.cameras.length;
  button.addEventListener("click", () => {
    wide = !wide;
    button.textContent = wide ? "Frame the movement" : "Show the cameras";
    setDistance(wide ? far : near);
  });
  return near;
}
function cameraSide(cameras, target) {
  const side = new THREE.Vector3();
  for (const c of cameras) side.add(new THREE.Vector3(...c.centre).sub(target).normalize());
  return cameras.length && side.lengthSq() > 1e-6 ? Math.atan2(side.y, side.x) : -Math.PI / 2;
}
function countDrawnPixels(renderer, width, height) {
  const gl = renderer.getContext(), pixels = new Uint8Array(width * height * 4);
  gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
  const r = (BACKGROUND >> 16) & 255, g = (BACKGROUND >> 8) & 255, b = BACKGROUND & 255;
  let n = 0;
  for (let i = 0; i < pixels.length; i += 4)
    n += Math.abs(pixels[i] - r) + Math.abs(pixels[i + 1] - g) + Math.abs(pixels[i + 2] - b) > 30;
  return n;
}
function drawMovement(data) {
  const canvas = document.getElementById("view3d"), geometry = data.geometry, isObject = isObjectPoint(data);
  const moving = Object.entries(data.trajectories).filter(([m, s]) => !isObject(m) && s.length);
  const colours = {};
  moving.forEach(([m], i) => { colours[m] = COLOURS[i % COLOURS.length]; });
  const everything = [];
  for (const [, s] of moving) for (const q of s) everything.push([q[1], q[2], q[3]]);
  for (const p of geometry.object_points) everything.push(p.xyz);
  const sceneBox = sceneBounds(everything.length ? everything : [[0, 0, 0]]);
  const target = sceneBox.getCenter(new THREE.Vector3()), extent = Math.max(sceneBox.getSize(new THREE.Vector3()).length(), 1e-3);
  const renderer = new THREE.WebGLRenderer({canvas: canvas, antialias: true, preserveDrawingBuffer: true});
  renderer.setClearColor(BACKGROUND);
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(40, 1, extent / 1000, extent * 1000);
  camera.up.set(0, 0, 1);
  const size = extent / 40;
  addCameras(scene, geometry.cameras, target, size * 3);
  addObjectPoints(scene, geometry.object_points, size * 0.6);
  addTrails(scene, moving, m => colours[m]);
  const dots = moving.map(([m]) => {
    const dot = new THREE.Mesh(new THREE.SphereGeometry(size * 0.5, 12, 8), new THREE.MeshBasicMaterial({color: colours[m]}));
    scene.add(dot);
    return dot;
  });
  const index = {};
  moving.forEach(([m], i) => { index[m] = i; });
  const segments = geometry.segments.filter(([a, b]) => a in index && b in index);
  const bones = new THREE.BufferGeometry();
  bones.setAttribute("position", new THREE.BufferAttribute(new Float32Array(segments.length * 6), 3));
  scene.add(new THREE.LineSegments(bones, new THREE.LineBasicMaterial({color: 0x1d2430})));
  const times = moving.flatMap(([, s]) => [s[0][0], s[s.length - 1][0]]);
  const t0 = times.length ? Math.min(...times) : 0, t1 = times.length ? Math.max(...times) : 0;
  const draw = () => {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== w || canvas.height !== h) {
      // 40 degrees across the narrower side, so that a phone's tall view shows the same.
      renderer.setSize(w, h, false);
      camera.aspect = w / h;
      camera.fov = camera.aspect < 1 ? 2 * Math.atan(Math.tan(Math.PI / 9) / camera.aspect) * 180 / Math.PI : 40;
      camera.updateProjectionMatrix();
    }
    renderer.render(scene, camera);
  };
  const show = t => {
    const at = moving.map(([, s]) => positionAt(s, t));
    at.forEach((s, i) => { dots[i].visible = !!s; if (s) dots[i].position.set(s[1], s[2], s[3]); });
    const buffer = bones.attributes.position.array;
    segments.forEach(([a, b], k) => {
      const pa = at[index[a]], pb = at[index[b]];
      const ends = pa && pb ? [pa, pb] : [null, null];
      ends.forEach((s, e) => { for (let d = 0; d < 3; ++d) buffer[k * 6 + e * 3 + d] = s ? s[1 + d] : target.getComponent(d); });
    });
    bones.attributes.position.needsUpdate = true;
    document.getElementById("time-label").textContent = fmt(t, 3) + " s";
    draw();
  };
  const setDistance = orbit(canvas, camera, target, cameraSide(geometry.cameras, target), 1.6 * extent, draw);
  framing(geometry, target, extent, setDistance);
  return playback(t0, t1, show, () => countDrawnPixels(renderer, canvas.width, canvas.height));
}
// Play/pause and the time slider, in real time, looping.
function playback(t0, t1, show, measure) {
  const slider = document.getElementById("time"), button = document.getElementById("play");
  let t = t0, playing = true, last = null;
  const toSlider = () => { slider.value = t1 > t0 ? Math.round((t - t0) / (t1 - t0) * 1000) : 0; };
  slider.addEventListener("input", () => { t = t0 + (t1 - t0) * slider.value / 1000; show(t); });
  button.addEventListener("click", () => { playing = !playing; button.textContent = playing ? "Pause" : "Play"; last = null; });
  const step = now => {
    if (playing && last !== null && t1 > t0) { t = t0 + (t - t0 + (now - last) / 1000) % (t1 - t0); toSlider(); show(t); }
    last = now;
    requestAnimationFrame(step);
  };
  show(t);
  const drawn = measure();
  requestAnimationFrame(step);
  return drawn;
}

window.addEventListener("error", e => { document.body.dataset.status = "error: " + e.message; });
try {
  const data = JSON.parse(document.getElementById("data").textContent);
  drawAnswer(data);
  const pixels = drawMovement(data);
  drawCurves(data);
  drawResiduals(data);
  drawCalibration(data);
  drawTables(data);
  document.body.dataset.viewPixels = pixels;
  document.body.dataset.status = "ok";
} catch (e) {
  document.body.dataset.status = "error: " + e.message;
}
