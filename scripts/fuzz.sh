#!/usr/bin/env bash
# The libFuzzer targets (fuzz/), built with clang into build-sanitize/
# (scripts/build-sanitized.sh).
#   scripts/fuzz.sh replay            run every target once over its corpus
#                                     (fuzz/corpus/<target>: seeds and every
#                                     input that ever crashed it); CI does this
#   scripts/fuzz.sh run SECONDS [T..] fuzz targets T (default all) for SECONDS
#                                     each, two at a time; new inputs go to
#                                     build-sanitize/found/<target>, crashes to
#                                     build-sanitize/crashes/<target>
set -euo pipefail
cd "$(dirname "$0")/.."
targets_all="uv_csv dlt_csv object_json report_json xypts openpose scene_json video tag_model"
scripts/build-sanitized.sh > /dev/null
export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1
case "${1:-replay}" in
  replay)
    status=0
    for t in $targets_all; do
      if build-sanitize/fuzz/${t}_fuzz -runs=0 fuzz/corpus/$t > build-sanitize/$t.replay.log 2>&1; then
        echo "$t: $(ls fuzz/corpus/$t | wc -l) inputs replayed clean"
      else
        echo "$t: FAILED on its corpus:"; tail -40 build-sanitize/$t.replay.log; status=1
      fi
    done
    exit $status
    ;;
  run)
    seconds=${2:?seconds per target}
    shift 2
    targets=${*:-$targets_all}
    for t in $targets; do
      mkdir -p build-sanitize/found/$t build-sanitize/crashes/$t
      echo "build-sanitize/fuzz/${t}_fuzz -max_total_time=$seconds -max_len=65536 -timeout=10 -rss_limit_mb=4096 \
-artifact_prefix=build-sanitize/crashes/$t/ -print_final_stats=1 build-sanitize/found/$t fuzz/corpus/$t \
> build-sanitize/$t.log 2>&1 || echo \"$t: stopped, see build-sanitize/$t.log\""
    done | xargs -P 2 -I{} bash -c "{}"
    for t in $targets; do echo "== $t"; grep -E "stat::number_of_executed_units|stat::average_exec_per_sec|stat::new_units_added|ERROR|SUMMARY" build-sanitize/$t.log || true; done
    ;;
  *) echo "usage: scripts/fuzz.sh replay | run SECONDS [TARGET...]" >&2; exit 2 ;;
esac
