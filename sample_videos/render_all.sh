#!/usr/bin/env bash
# Renders every sample scene into sample_videos/<name>/ (the two committed
# ones are replaced only with --force).
set -euo pipefail
cd "$(dirname "$0")"
bin=../build/pipeline/dltsync
for scene in *.json; do
  name=${scene%.json}
  "$bin" render "$scene" --out "$name" "$@"
done
