#!/usr/bin/env bash
# Long recordings: peak memory against length. The committed 3 s sample pair repeated
# (packets copied, timestamps continued, no re-encoding) into recordings of
# each length given (minutes; default 1 4 16), then `dltsync detect` on one
# camera, and `dltsync run` and `dltsync check-genlock` on the pair, each with
# its peak resident memory and wall time (GNU time). The files go to a scratch directory and are
# removed at the end. The motion repeats every 3 s, so run gets
# --max-offset 1 to stay unambiguous. Its offset is not the sample's 13.7 ms:
# at each copy's start the motion jumps back in both cameras at the same
# camera time, which no single offset explains, and the splines across the
# jumps pull it towards 0 (about 4 ms, from the whole recording as from
# windows). This measures memory, not accuracy.
# Run: bench/long_recording.sh [MINUTES...]   (after scripts/build.sh; DLTSYNC_BIN=path
# to measure another build of dltsync)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${DLTSYNC_BIN:-build/pipeline/dltsync}  # a copy, to keep building while this runs
repeat=build/bench/repeat_video
samples=sample_videos/giant_circles
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
minutes=${*:-1 4 16}
printf '| minutes | frames per camera | detect: peak RSS (MB) | detect: wall (s) | run, 2 cameras: peak RSS (MB) | run: wall (s) | check-genlock: peak RSS (MB) | check-genlock: wall (s) |\n'
printf '|---|---|---|---|---|---|---|---|\n'
for m in $minutes; do
  copies=$((m * 20))  # 3 s a copy
  for c in 1 2; do "$repeat" "$samples/cam$c.mp4" "$copies" "$scratch/cam$c.mp4"; done
  /usr/bin/time -f "%M %e" -o "$scratch/detect.time" "$bin" detect "$scratch/cam1.mp4" --out "$scratch/uv.csv" > /dev/null
  /usr/bin/time -f "%M %e" -o "$scratch/run.time" "$bin" run "$scratch/cam1.mp4" "$scratch/cam2.mp4" \
    --object "$samples/object.json" --out "$scratch/run" --max-offset 1 > /dev/null
  /usr/bin/time -f "%M %e" -o "$scratch/genlock.time" "$bin" check-genlock "$scratch/cam1.mp4" "$scratch/cam2.mp4" \
    --object "$samples/object.json" --max-offset 1 > /dev/null || true  # exit 3: not genlocked
  read -r detect_kb detect_s < "$scratch/detect.time"
  read -r run_kb run_s < "$scratch/run.time"
  # GNU time puts "Command exited with non-zero status 3" first: the figures are the last line.
  read -r genlock_kb genlock_s < <(tail -n 1 "$scratch/genlock.time")
  printf '| %s | %s | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f |\n' "$m" "$((copies * 150))" "$((detect_kb))e-3" \
    "$detect_s" "$((run_kb))e-3" "$run_s" "$((genlock_kb))e-3" "$genlock_s"
  rm -rf "$scratch/run" "$scratch"/*.mp4 "$scratch/uv.csv"
done
