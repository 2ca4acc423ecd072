#!/usr/bin/env bash
# The libFuzzer targets (fuzz/), built with clang into build-fuzz/.
#   scripts/fuzz.sh replay            run every target once over its corpus
#                                     (fuzz/corpus/<target>: seeds and every
#                                     input that ever crashed it); CI does this
#   scripts/fuzz.sh run SECONDS [T..] fuzz targets T (default all) for SECONDS
#                                     each, two at a time; new inputs go to
#                                     build-fuzz/found/<target>, crashes to
#                                     build-fuzz/crashes/<target>
set -euo pipefail
cd "$(dirname "$0")/.."
targets_all="uv_csv dlt_csv object_json report_json xypts openpose scene_json video"
if [ ! -f build-fuzz/CMakeCache.txt ]; then
  cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
    -DDLTSYNC_FUZZ=ON -DDLTSYNC_BUILD_TESTS=OFF -DDLTSYNC_BUILD_BENCH=OFF > /dev/null
fi
cmake --build build-fuzz -j"$(nproc)" $(for t in $targets_all; do echo --target "${t}_fuzz"; done)
export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1
case "${1:-replay}" in
  replay)
    status=0
    for t in $targets_all; do
      if build-fuzz/fuzz/${t}_fuzz -runs=0 fuzz/corpus/$t > build-fuzz/$t.replay.log 2>&1; then
        echo "$t: $(ls fuzz/corpus/$t | wc -l) inputs replayed clean"
      else
        echo "$t: FAILED on its corpus:"; tail -40 build-fuzz/$t.replay.log; status=1
      fi
    done
    exit $status
    ;;
  run)
    seconds=${2:?seconds per target}
    shift 2
    targets=${*:-$targets_all}
    for t in $targets; do
      mkdir -p build-fuzz/found/$t build-fuzz/crashes/$t
      echo "build-fuzz/fuzz/${t}_fuzz -max_total_time=$seconds -max_len=65536 -timeout=10 -rss_limit_mb=4096 \
-artifact_prefix=build-fuzz/crashes/$t/ -print_final_stats=1 build-fuzz/found/$t fuzz/corpus/$t \
> build-fuzz/$t.log 2>&1 || echo \"$t: stopped, see build-fuzz/$t.log\""
    done | xargs -P 2 -I{} bash -c "{}"
    for t in $targets; do echo "== $t"; grep -E "stat::number_of_executed_units|stat::average_exec_per_sec|stat::new_units_added|ERROR|SUMMARY" build-fuzz/$t.log || true; done
    ;;
  *) echo "usage: scripts/fuzz.sh replay | run SECONDS [TARGET...]" >&2; exit 2 ;;
esac
