#!/usr/bin/env bash
# sync and reconstruct on long digitised CSVs: peak memory (GNU time) and
# wall time against the recording's length, for this build and, when given,
# another dltsync binary (a baseline measured in the same run).
#   bench/long_csv.sh [BASELINE_BINARY] [MINUTES...]     (default minutes: 1 10)
# The CSVs are the giant-circles sample's (run on it first: scripts/run-sample.sh)
# tiled end to end: 3 s of cam1 and cam2 repeated, frames and times shifted,
# so the movement repeats every 3 s and the offset is ambiguous (the sync says
# so); what is measured is memory and time, not the offset.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh > /dev/null
baseline=""
if [ $# -gt 0 ] && [ -x "$1" ]; then baseline=$1; shift; fi
minutes=${*:-1 10}
src=out/giant_circles
[ -f $src/cam1_uv.csv ] || { echo "run scripts/run-sample.sh first" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for m in $minutes; do
  for c in 1 2; do
    awk -F, -v OFS=, -v reps=$((m * 20)) 'NR == 1 { print; next } { row[n++] = $0 }
      END { for (k = 0; k < reps; ++k) for (i = 0; i < n; ++i) { split(row[i], f, ",");
            f[1] += 150 * k; f[2] = sprintf("%.9f", f[2] + 3.0 * k); s = f[1];
            for (j = 2; j <= length(f); ++j) s = s "," f[j]; print s } }' \
      $src/cam${c}_uv.csv > "$work/m${m}_cam$c.csv"
  done
done
measure() {  # binary label minutes -> "label sync_MB sync_s reconstruct_MB reconstruct_s"
  local bin=$1 m=$2 d="$work/m$2"
  /usr/bin/time -f "%M %e" -o "$d.sync.time" "$bin" sync --dlt $src/dlt.csv --uv "${d}_cam1.csv" --uv "${d}_cam2.csv" \
    --out "$d.report.json" > /dev/null 2>&1 || true
  /usr/bin/time -f "%M %e" -o "$d.rec.time" "$bin" reconstruct --dlt $src/dlt.csv --uv "${d}_cam1.csv" \
    --uv "${d}_cam2.csv" --report "$d.report.json" --out "$d.points.csv" > /dev/null 2>&1 || true
  read -r sm ss < <(tail -1 "$d.sync.time")
  read -r rm rs < <(tail -1 "$d.rec.time")
  printf "| %s | %d | %d | %s | %d | %s |\n" "$3" "$m" $((sm / 1024)) "$ss" $((rm / 1024)) "$rs"
}
echo "| binary | minutes | sync peak RSS (MB) | sync wall (s) | reconstruct peak RSS (MB) | reconstruct wall (s) |"
echo "|---|---|---|---|---|---|"
for m in $minutes; do
  measure build/pipeline/dltsync "$m" "this build"
  if [ -n "$baseline" ]; then measure "$baseline" "$m" "baseline"; fi
done
