#!/usr/bin/env bash
# Every command's outputs on both committed samples, from two dltsync
# binaries, compared file by file (the command line recorded in the
# provenance aside): what a refactoring must leave unchanged.
#   bench/compare_outputs.sh OLD_BINARY [NEW_BINARY]   (new: build/pipeline/dltsync)
# Prints one line per file that differs, with the diff's first lines.
set -euo pipefail
cd "$(dirname "$0")/.."
old=$(readlink -f "$1")
new=$(readlink -f "${2:-build/pipeline/dltsync}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
outputs() {  # binary dir
  local b=$1 o=$2
  mkdir -p "$o"
  for s in giant_circles genlocked; do
    local d=sample_videos/$s r=$work/out/$s
    "$b" run $d/cam1.mp4 $d/cam2.mp4 --object $d/object.json --out "$r" --force > "$o/$s.run.txt" 2>&1 || true
    "$b" check-genlock $d/cam1.mp4 $d/cam2.mp4 --object $d/object.json > "$o/$s.check-genlock.txt" 2>&1 || true
    "$b" sync --dlt "$r/dlt.csv" --uv "$r/cam1_uv.csv" --uv "$r/cam2_uv.csv" --out "$work/out/sync.json" \
      > "$o/$s.sync.txt" 2>&1 || true
    "$b" reconstruct --dlt "$r/dlt.csv" --uv "$r/cam1_uv.csv" --uv "$r/cam2_uv.csv" --report "$work/out/sync.json" \
      --out "$work/out/points.csv" > "$o/$s.reconstruct.txt" 2>&1 || true
    "$b" calibrate --object $d/object.json --uv "$r/cam1_uv.csv" --uv "$r/cam2_uv.csv" --out "$work/out/dlt.csv" \
      > "$o/$s.calibrate.txt" 2>&1 || true
    "$b" detect $d/cam1.mp4 --out "$work/out/detect.csv" > "$o/$s.detect.txt" 2>&1 || true
    for f in "$r"/* "$work/out/sync.json" "$work/out/points.csv" "$work/out/dlt.csv" "$work/out/detect.csv"; do
      sed "s|$b|DLTSYNC|g" "$f" > "$o/$s.$(basename "$f")"
    done
    rm -rf "$r"
  done
}
outputs "$old" "$work/old"
outputs "$new" "$work/new"
same=0
for f in "$work"/old/*; do
  n=$work/new/$(basename "$f")
  if cmp -s "$f" "$n"; then same=$((same + 1)); else
    echo "differs: $(basename "$f")"
    diff "$f" "$n" | head -8 | cut -c1-160 | sed 's/^/    /' || true
  fi
done
echo "$same files identical"
