#!/usr/bin/env bash
# The main job on the bundled sample: four webcams of a caliscope session
# (real data, BSD-2; their true offsets come from capture timestamps, see
# tests/data/realdata/README.md), synchronised by dltsync sync.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
data=tests/data/realdata/caliscope/post_optimization
mkdir -p out
build/pipeline/dltsync sync --dlt "$data/dlt.csv" \
  --uv "$data/cam1_uv.csv" --uv "$data/cam2_uv.csv" --uv "$data/cam3_uv.csv" --uv "$data/cam4_uv.csv" \
  --out out/sample_report.json
echo "true offsets (from the capture timestamps): $(tr -d ' \n' < "$data/truth.json" | sed 's/.*"offsets_s":\[\([^]]*\)\].*/\1/') s"
echo "report written to out/sample_report.json"
