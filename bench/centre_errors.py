#!/usr/bin/env python3
"""Digitised tag centres against a rendering's truth (dltsync render).

    bench/centre_errors.py TRUTH.json CAM1_UV.csv [CAM2_UV.csv ...]

For each camera (the CSVs in the truth's camera order), the distance in
pixels of every row from its true image position: body tags (the moving
landmarks, from truth.json's samples of that frame) and the object's static
tags (object_uv) apart, as rows, median, 90th and 99th percentiles and
maximum; the body tags' error along their image velocity v (from the truth
at the frames either side), fitted as k |v| + c by least squares: k, in
microseconds, is how far the detections lead (+) or lag their true
positions in time: a pointer to what biases an offset, not a prediction
of it (the reconstruction weighs each camera's directions, and a bias in
a fixed image direction shows here too where the movement's direction
goes with its place in the image); then, per static tag, the median
signed error (du, dv), which a median over frames does not remove.
Standard library only.
"""
import csv
import json
import math
import statistics
import sys


def percentile(values, q):
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def errors(truth_camera, uv_csv):
    samples = {s["index"]: s["landmarks"] for s in truth_camera["samples"]}
    static = truth_camera["object_uv"]
    body, per_static, along = [], {}, []
    with open(uv_csv) as f:
        for row in csv.DictReader(f):
            marker, u, v = row["marker"], float(row["u"]), float(row["v"])
            frame = int(row["frame"])
            landmarks = samples.get(frame, {})
            if marker in landmarks:
                tu, tv = landmarks[marker]["uv"]
                body.append(math.hypot(u - tu, v - tv))
                before, after = samples.get(frame - 1, {}), samples.get(frame + 1, {})
                if marker in before and marker in after:
                    # px per frame: k comes out in frames, scaled by the rate below.
                    vu = 0.5 * (after[marker]["uv"][0] - before[marker]["uv"][0])
                    vv = 0.5 * (after[marker]["uv"][1] - before[marker]["uv"][1])
                    speed = math.hypot(vu, vv)
                    if speed > 0.02:
                        along.append((speed, ((u - tu) * vu + (v - tv) * vv) / speed))
            elif marker in static:
                tu, tv = static[marker]
                per_static.setdefault(marker, []).append((u - tu, v - tv))
    return body, per_static, along


def lead(along):
    """k and c of along = k speed + c, and k's standard error."""
    n = len(along)
    mean_x = sum(x for x, _ in along) / n
    mean_y = sum(y for _, y in along) / n
    sxx = sum((x - mean_x) ** 2 for x, _ in along)
    k = sum((x - mean_x) * (y - mean_y) for x, y in along) / sxx
    c = mean_y - k * mean_x
    residual = sum((y - c - k * x) ** 2 for x, y in along) / (n - 2)
    return k, c, math.sqrt(residual / sxx)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        truth = json.load(f)
    for c, path in enumerate(sys.argv[2:]):
        body, per_static, along = errors(truth["cameras"][c], path)
        flat = [math.hypot(du, dv) for rows in per_static.values() for du, dv in rows]
        for kind, e in (("body", body), ("static", flat)):
            if e:
                print(f"cam{c + 1} {kind}: {len(e)} rows, median {statistics.median(e):.3f} px, "
                      f"p90 {percentile(e, 0.9):.3f}, p99 {percentile(e, 0.99):.3f}, max {max(e):.3f}")
        if len(along) > 2:
            k, constant, se = lead(along)
            us_per_frame = 1e6 / truth["cameras"][c]["fps"]
            print(f"cam{c + 1} body along the velocity: leads by {k * us_per_frame:+.2f} us "
                  f"(s.e. {se * us_per_frame:.2f}) and {constant:+.4f} px, {len(along)} rows")
        for marker, rows in sorted(per_static.items(), key=lambda kv: int(kv[0][3:]) if kv[0][3:].isdigit() else 0):
            du = statistics.median(r[0] for r in rows)
            dv = statistics.median(r[1] for r in rows)
            print(f"  {marker}: {len(rows)} frames, median du {du:+.3f} dv {dv:+.3f} px")


if __name__ == "__main__":
    main()
