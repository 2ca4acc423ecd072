#!/usr/bin/env python3
"""Digitised tag centres against a rendering's truth (dltsync render).

    bench/centre_errors.py TRUTH.json CAM1_UV.csv [CAM2_UV.csv ...]

For each camera (the CSVs in the truth's camera order), the distance in
pixels of every row from its true image position: body tags (the moving
landmarks, from truth.json's samples of that frame) and the object's static
tags (object_uv) apart, as rows, median, 90th and 99th percentiles and
maximum; then, per static tag, the median signed error (du, dv), which a
median over frames does not remove. Standard library only.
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
    body, per_static = [], {}
    with open(uv_csv) as f:
        for row in csv.DictReader(f):
            marker, u, v = row["marker"], float(row["u"]), float(row["v"])
            landmarks = samples.get(int(row["frame"]), {})
            if marker in landmarks:
                tu, tv = landmarks[marker]["uv"]
                body.append(math.hypot(u - tu, v - tv))
            elif marker in static:
                tu, tv = static[marker]
                per_static.setdefault(marker, []).append((u - tu, v - tv))
    return body, per_static


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        truth = json.load(f)
    for c, path in enumerate(sys.argv[2:]):
        body, per_static = errors(truth["cameras"][c], path)
        flat = [math.hypot(du, dv) for rows in per_static.values() for du, dv in rows]
        for kind, e in (("body", body), ("static", flat)):
            if e:
                print(f"cam{c + 1} {kind}: {len(e)} rows, median {statistics.median(e):.3f} px, "
                      f"p90 {percentile(e, 0.9):.3f}, p99 {percentile(e, 0.99):.3f}, max {max(e):.3f}")
        for marker, rows in sorted(per_static.items(), key=lambda kv: int(kv[0][3:]) if kv[0][3:].isdigit() else 0):
            du = statistics.median(r[0] for r in rows)
            dv = statistics.median(r[1] for r in rows)
            print(f"  {marker}: {len(rows)} frames, median du {du:+.3f} dv {dv:+.3f} px")


if __name__ == "__main__":
    main()
