#!/usr/bin/env bash
# The main job on a bundled sample: two rendered cameras filming giant
# circles on a high bar, cam2 started 13.7 ms (0.685 frames) after cam1 (see
# sample_videos/README.md): decode, digitise, calibrate, synchronise and
# reconstruct into out/giant_circles/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh dltsync  # the binary only: the test command builds the rest
s=sample_videos/giant_circles
build/pipeline/dltsync run "$s/cam1.mp4" "$s/cam2.mp4" --object "$s/object.json" \
  --markers calibration/markers_15_landmarks.json --out out/giant_circles --force
echo "true offset of cam2: +13.700 ms (sample_videos/README.md)"
