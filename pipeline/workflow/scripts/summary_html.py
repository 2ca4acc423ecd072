"""summary.html: one self-contained page (inline CSS and SVG, no script, no
network) for a session: per camera, its offset in each trial with the 95%
interval, the camera's pattern (the tolerance band of a genlocked camera,
the drift line of a free-running one) and the trials that break it in red;
then one table row per trial, linking its report.html."""
import html
import math
from datetime import datetime, timezone

WIDTH, HEIGHT = 960, 280
LEFT, RIGHT, TOP, BOTTOM = 90, 20, 20, 70  # margins, px: tick labels sit in them


def esc(text):
    return html.escape(str(text), quote=True)


def nice_ticks(lo, hi, count=5):
    span = hi - lo
    raw = span / count
    magnitude = 10 ** math.floor(math.log10(raw))
    step = min((m * magnitude for m in (1, 2, 2.5, 5, 10) if m * magnitude >= raw), default=raw)
    first = math.ceil(lo / step) * step
    ticks = []
    while first <= hi + 1e-12 * span:
        ticks.append(first)
        first += step
    return ticks


def y_range(values):
    lo, hi = min(values), max(values)
    if hi - lo < 1e-6:
        lo, hi = lo - 0.5, hi + 0.5
    pad = 0.08 * (hi - lo)
    return lo - pad, hi + pad


def camera_plot(trials, camera, pattern):
    kind, line, flags, entries = pattern
    names = [t["trial"] for t in trials]
    values = [v for c, _ in entries.values() for v in (c["ci95_s"][0] * 1e3, c["ci95_s"][1] * 1e3)]
    if kind == "genlocked":
        values += [tol * 1e3 * s for _, tol in entries.values() for s in (-1, 1)]
    if not values:
        return f'<p class="none">{esc(camera)}: no trial determined its offset.</p>'
    lo, hi = y_range(values)
    inner_w, inner_h = WIDTH - LEFT - RIGHT, HEIGHT - TOP - BOTTOM
    step = inner_w / max(len(names), 1)
    x = lambda i: LEFT + step * (i + 0.5)
    y = lambda v: TOP + inner_h * (hi - v) / (hi - lo)
    parts = [f'<svg class="plot" viewBox="0 0 {WIDTH} {HEIGHT}" width="{WIDTH}" height="{HEIGHT}" role="img" '
             f'aria-label="{esc(camera)} offset across the session">']
    for tick in nice_ticks(lo, hi):
        parts.append(f'<line class="grid" x1="{LEFT}" x2="{WIDTH - RIGHT}" y1="{y(tick):.1f}" y2="{y(tick):.1f}"/>'
                     f'<text class="tick" x="{LEFT - 8}" y="{y(tick) + 4:.1f}" text-anchor="end">{tick:g}</text>')
    parts.append(f'<text class="axis" x="16" y="{TOP + inner_h / 2:.0f}" transform="rotate(-90 16 '
                 f'{TOP + inner_h / 2:.0f})" text-anchor="middle">{esc(camera)} offset (ms)</text>')
    if kind == "genlocked" and entries:
        tol = max(t for _, t in entries.values()) * 1e3
        parts.append(f'<rect class="band" x="{LEFT}" width="{inner_w}" y="{y(tol):.1f}" '
                     f'height="{y(-tol) - y(tol):.1f}"><title>genlock tolerance +/-{tol:.3f} ms</title></rect>')
    if line:
        slope, intercept = line
        parts.append(f'<line class="drift" x1="{x(0):.1f}" x2="{x(len(names) - 1):.1f}" '
                     f'y1="{y(intercept * 1e3):.1f}" y2="{y((intercept + slope * (len(names) - 1)) * 1e3):.1f}"/>')
    for i, name in enumerate(names):
        parts.append(f'<text class="trial" x="{x(i):.1f}" y="{HEIGHT - BOTTOM + 14}" text-anchor="end" '
                     f'transform="rotate(-35 {x(i):.1f} {HEIGHT - BOTTOM + 14})">{esc(name)}</text>')
        if name not in entries:
            parts.append(f'<text class="missing" x="{x(i):.1f}" y="{TOP + inner_h - 4}" text-anchor="middle">'
                         f'×<title>{esc(name)}: no offset (failed or undetermined)</title></text>')
            continue
        c, _ = entries[name]
        cls = "point flagged" if name in flags else "point"
        tip = f"{name}: {c['offset_s'] * 1e3:+.4f} ms [{c['ci95_s'][0] * 1e3:+.4f}, {c['ci95_s'][1] * 1e3:+.4f}]"
        if name in flags:
            tip += " - " + flags[name]
        parts.append(f'<g class="{cls}" data-trial="{esc(name)}"><title>{esc(tip)}</title>'
                     f'<line x1="{x(i):.1f}" x2="{x(i):.1f}" y1="{y(c["ci95_s"][0] * 1e3):.1f}" '
                     f'y2="{y(c["ci95_s"][1] * 1e3):.1f}"/>'
                     f'<circle cx="{x(i):.1f}" cy="{y(c["offset_s"] * 1e3):.1f}" r="4"/></g>')
    parts.append("</svg>")
    what = {"genlocked": "genlocked (its tolerance band shaded)",
            "free-running": "free-running" + (" (the session's drift dashed)" if line else "")}[kind]
    return f'<h3>{esc(camera)}: {what}</h3>' + "".join(parts)


def table(rows, cameras):
    head = ["trial", "verdict"] + [f"{c} offset (ms) [95%]" for c in cameras] + \
           ["DLT error", "frames / markers", "message or flag"]
    out = ["<table><thead><tr>" + "".join(f"<th>{esc(h)}</th>" for h in head) + "</tr></thead><tbody>"]
    for row in rows:
        failed = row["exit_status"] != 0
        flags = [row[f"{c}_flag"] for c in cameras if row.get(f"{c}_flag")]
        cls = "failed" if failed else ("flagged" if flags else "")
        name = esc(row["trial"])
        link = f'<a href="{esc(row["report"])}">{name}</a>' if row["report"] else name
        cells = [link, esc(row["verdict"])]
        for c in cameras:
            if row.get(f"{c}_offset_ms"):
                cells.append(f'{esc(row[f"{c}_offset_ms"])} [{esc(row[f"{c}_ci95_low_ms"])}, '
                             f'{esc(row[f"{c}_ci95_high_ms"])}]')
            else:
                cells.append(esc(row.get(f"{c}_note") or ("undetermined" if not failed else "")))
        cells.append(f'{esc(row["dlt_error"])} {esc(row["units"])}' if row["dlt_error"] else "")
        cells.append(f'{row["frames_used"]} / {row["markers_used"]}' if not failed else "")
        cells.append(esc("; ".join(flags)) if not failed else f'exit {row["exit_status"]}: {esc(row["message"])}')
        out.append(f'<tr class="{cls}" data-trial="{name}">' + "".join(f"<td>{c}</td>" for c in cells[:-1]) +
                   f'<td class="message">{cells[-1]}</td></tr>')
    return "".join(out) + "</tbody></table>"


STYLE = """
body{font:15px/1.45 system-ui,sans-serif;margin:24px auto;max-width:1000px;padding:0 16px;color:#1d2430}
h1{font-size:22px;margin:0 0 4px} h3{font-size:16px;margin:22px 0 4px} .meta{color:#5b6472;margin:0 0 16px}
.counts span{display:inline-block;margin-right:18px} .counts b{font-size:20px}
svg.plot{max-width:100%;height:auto;display:block} .grid{stroke:#e3e7ee} .tick,.trial{font-size:12px;fill:#5b6472}
.axis{font-size:13px;fill:#1d2430} .band{fill:#d9f0df} .drift{stroke:#8a94a6;stroke-dasharray:6 4}
.point line{stroke:#2f6fdb;stroke-width:2} .point circle{fill:#2f6fdb}
.flagged line{stroke:#d1372b} .flagged circle{fill:#d1372b} .missing{fill:#9aa3b2;font-size:16px}
table{border-collapse:collapse;width:100%;margin-top:18px;font-size:14px}
th,td{text-align:left;padding:5px 8px;border-bottom:1px solid #e3e7ee;vertical-align:top}
td{white-space:nowrap} td.message{white-space:normal}
tr.failed td{background:#fdecea} tr.flagged td{background:#fff6e0} .none{color:#5b6472}
"""


def summary_page(trials, rows, cameras, patterns):
    failed = sum(1 for r in rows if r["exit_status"] != 0)
    flagged = sum(1 for r in rows if any(r.get(f"{c}_flag") for c in cameras))
    undetermined = sum(1 for r in rows if r["exit_status"] == 0 and r["determined"] != "true")
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    counts = (f'<p class="counts"><span><b id="trials">{len(rows)}</b> trials</span>'
              f'<span><b id="failed">{failed}</b> failed</span>'
              f'<span><b id="undetermined">{undetermined}</b> undetermined</span>'
              f'<span><b id="flagged">{flagged}</b> flagged</span></p>')
    plots = "".join(camera_plot(trials, c, patterns[c]) for c in cameras)
    return (f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>dltsync session summary</title>'
            f'<meta name="viewport" content="width=device-width, initial-scale=1"><style>{STYLE}</style></head>'
            f'<body><h1>dltsync session summary</h1><p class="meta">{len(rows)} trials, written {stamp}; '
            f'offsets on the reference camera\'s clock, with their 95% intervals</p>{counts}{plots}'
            f'{table(rows, cameras)}</body></html>\n')
