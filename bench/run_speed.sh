#!/usr/bin/env bash
# End-to-end speed of `dltsync run`, as ratios measured in the same run:
# run's wall time divided by the wall time of bare FFmpeg decoding of the
# same files (build/bench/decode_only: libavformat + libavcodec, nothing
# else), and run's peak resident memory (GNU time), for
#   - 720p and 1080p pairs (10 s at 50 fps, giant circles, H.264 CRF 20),
#   - 2 and 3 cameras (720p), and the 720p pair with the calibration
#     refined jointly with the timing (--refine-calibration on), with
#     every tag's centre from its pattern's fit (--tag-centres model) and
#     with the moving tags' (--tag-centres auto), these also on the 1080p
#     and the gym-like pairs,
#   - 10, 20 and 40 s (the 720p pair repeated without re-encoding; the
#     motion then repeats, so these runs get --max-offset 1),
#   - and a scene that looks like a gym (sample_videos/cluttered_circles.json:
#     a cluttered background, 0.14 m body tags, sensor noise 2.0, CRF 23,
#     4 ms exposure) at 720p and 1080p, 2 and 3 cameras.
# The renderings go to a scratch directory, removed at the end.
# Run: bench/run_speed.sh [SECONDS]   (after scripts/build.sh; about 15 min)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/pipeline/dltsync
decode=build/bench/decode_only
repeat=build/bench/repeat_video
seconds=${1:-10}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

# scene WIDTH HEIGHT FOCAL CAMERAS [gym]: giant circles seen by 2 or 3
# cameras, before the project's textured background or, with gym, the
# cluttered one with what goes with it.
scene() {
  local w=$1 h=$2 f=$3 n=$4 cams=""
  local background=textured tag=0.2 exposure=0.002 noise=1.5 crf=20
  [ "${5:-}" = gym ] && background=cluttered tag=0.14 exposure=0.004 noise=2.0 crf=23
  local positions=("[-2.0, -7.0, 2.0]" "[3.0, -6.8, 1.8]" "[0.5, -8.0, 4.0]") offsets=(0.0 0.0137 -0.0311)
  for ((c = 0; c < n; c++)); do
    [ -n "$cams" ] && cams+=","
    cams+="{\"name\": \"cam$((c + 1))\", \"size\": [$w, $h], \"focal_px\": $f, \"position\": ${positions[c]},
      \"look_at\": [0.3, 0, 2.7], \"fps\": 50, \"offset_s\": ${offsets[c]}, \"exposure_s\": $exposure,
      \"noise_sigma\": $noise, \"codec\": \"h264\", \"crf\": $crf}"
  done
  cat <<JSON
{"seed": 3, "duration_s": $seconds, "movement": "giant_circle", "background": "$background",
 "body_tag_size_m": $tag, "object": {"kind": "frame", "tag_size_m": 0.22}, "cameras": [$cams]}
JSON
}

# measure LABEL FRAMES RUN_OPTIONS VIDEO...: one table row.
measure() {
  local label=$1 frames=$2 options=$3
  shift 3
  /usr/bin/time -f "%e %M" -o "$scratch/decode.time" "$decode" "$@" > /dev/null
  /usr/bin/time -f "%e %M" -o "$scratch/run.time" "$bin" run "$@" --object "$object" --out "$scratch/run" \
    --force $options > "$scratch/run.log"
  read -r decode_s decode_kb < "$scratch/decode.time"
  read -r run_s run_kb < "$scratch/run.time"
  local offset
  offset=$(grep -m1 '^cam2: offset' "$scratch/run.log" | cut -d' ' -f3-4)
  printf '| %s | %s | %.2f | %.2f | %.1f | %.0f | %.0f | %s |\n' "$label" "$frames" "$decode_s" "$run_s" \
    "$(awk "BEGIN { print $run_s / $decode_s }")" "$((decode_kb))e-3" "$((run_kb))e-3" "$offset"
}

frames=$((seconds * 50))
scene 1280 720 950 3 > "$scratch/720.json"
scene 1920 1080 1425 2 > "$scratch/1080.json"
echo "rendering $seconds s at 720p (3 cameras) and 1080p (2 cameras) ..." >&2
"$bin" render "$scratch/720.json" --out "$scratch/720" > /dev/null
"$bin" render "$scratch/1080.json" --out "$scratch/1080" > /dev/null
object=$scratch/720/object.json
v720=("$scratch/720/cam1.mp4" "$scratch/720/cam2.mp4")

printf '| case | frames per camera | bare decoding (s) | run (s) | run / decoding | decoding peak RSS (MB) | run peak RSS (MB) | cam2 offset found (truth +13.7 ms) |\n'
printf '|---|---|---|---|---|---|---|---|\n'
measure "720p, 2 cameras, $seconds s" "$frames" "" "${v720[@]}"
measure "720p, 2 cameras, $seconds s, --refine-calibration on" "$frames" "--refine-calibration on" "${v720[@]}"
measure "720p, 2 cameras, $seconds s, --tag-centres model" "$frames" "--tag-centres model" "${v720[@]}"
measure "720p, 2 cameras, $seconds s, --tag-centres auto" "$frames" "--tag-centres auto" "${v720[@]}"
object=$scratch/1080/object.json
measure "1080p, 2 cameras, $seconds s" "$frames" "" "$scratch/1080/cam1.mp4" "$scratch/1080/cam2.mp4"
measure "1080p, 2 cameras, $seconds s, --tag-centres model" "$frames" "--tag-centres model" "$scratch/1080/cam1.mp4" \
  "$scratch/1080/cam2.mp4"
measure "1080p, 2 cameras, $seconds s, --tag-centres auto" "$frames" "--tag-centres auto" \
  "$scratch/1080/cam1.mp4" "$scratch/1080/cam2.mp4"
object=$scratch/720/object.json
measure "720p, 3 cameras, $seconds s" "$frames" "" "${v720[@]}" "$scratch/720/cam3.mp4"
scene 1280 720 950 3 gym > "$scratch/gym720.json"
scene 1920 1080 1425 2 gym > "$scratch/gym1080.json"
echo "rendering $seconds s of the gym-like scene at 720p (3 cameras) and 1080p (2 cameras) ..." >&2
"$bin" render "$scratch/gym720.json" --out "$scratch/gym720" > /dev/null
"$bin" render "$scratch/gym1080.json" --out "$scratch/gym1080" > /dev/null
object=$scratch/gym720/object.json
measure "gym-like, 720p, 2 cameras, $seconds s" "$frames" "" "$scratch/gym720/cam1.mp4" "$scratch/gym720/cam2.mp4"
measure "gym-like, 720p, 2 cameras, $seconds s, --tag-centres model" "$frames" "--tag-centres model" \
  "$scratch/gym720/cam1.mp4" "$scratch/gym720/cam2.mp4"
measure "gym-like, 720p, 2 cameras, $seconds s, --tag-centres auto" "$frames" "--tag-centres auto" \
  "$scratch/gym720/cam1.mp4" "$scratch/gym720/cam2.mp4"
measure "gym-like, 720p, 3 cameras, $seconds s" "$frames" "" "$scratch/gym720/cam1.mp4" "$scratch/gym720/cam2.mp4" \
  "$scratch/gym720/cam3.mp4"
object=$scratch/gym1080/object.json
measure "gym-like, 1080p, 2 cameras, $seconds s" "$frames" "" "$scratch/gym1080/cam1.mp4" "$scratch/gym1080/cam2.mp4"
object=$scratch/720/object.json
for times in 2 4; do
  for c in 1 2; do "$repeat" "$scratch/720/cam$c.mp4" "$times" "$scratch/long$c.mp4"; done
  measure "720p, 2 cameras, $((seconds * times)) s (repeated)" "$((frames * times))" "--max-offset 1" \
    "$scratch/long1.mp4" "$scratch/long2.mp4"
done
