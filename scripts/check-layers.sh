#!/usr/bin/env bash
# Fails when a layer includes a layer above it (design.md, "Layout"):
#   core <- spline, dlt <- sync <- synth; markers, video, detect, io <- core;
#   detect, synth <- markers; pipeline <- all; pipeline/cli <- pipeline.
# The build enforces the same through the include paths (a target sees only
# the headers of what it links); this names the offending line. ctest runs it
# as Layers.NoLayerIncludesAHigherOne.
set -euo pipefail
cd "$(dirname "$0")/.."
declare -A allowed=(
  [core]="core"
  [markers]="core markers"
  [spline]="core spline"
  [dlt]="core dlt"
  [sync]="core spline dlt sync"
  [io]="core io"
  [video]="core video"
  [detect]="core markers detect"
  [synth]="core markers spline dlt sync synth"
)
status=0
for layer in "${!allowed[@]}"; do
  [ -d "src/dltsync/$layer" ] || { echo "src/dltsync/$layer: a layer of the table that is not in the tree"; status=1; continue; }
  while IFS= read -r line; do
    used=$(sed -E 's|.*#include "dltsync/([a-z_]+)/.*|\1|' <<< "${line#*:*:}")
    if [[ " ${allowed[$layer]} " != *" $used "* ]]; then
      echo "$line: $layer may include only ${allowed[$layer]}"
      status=1
    fi
  done < <(grep -Hn '#include "dltsync/' src/dltsync/"$layer"/*.h src/dltsync/"$layer"/*.cc 2>/dev/null || true)
  if grep -Hn '#include "pipeline/' src/dltsync/"$layer"/* 2>/dev/null; then status=1; fi
done
for d in src/dltsync/*/; do
  name=$(basename "$d")
  [ -n "${allowed[$name]+x}" ] || { echo "src/dltsync/$name: not in the layer table of $0"; status=1; }
done
if grep -Hn '#include "pipeline/cli/' pipeline/*.h pipeline/*.cc; then
  echo "the pipeline library includes its command line"
  status=1
fi
exit $status
