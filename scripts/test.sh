#!/usr/bin/env bash
# The test suite, as CI runs it:
#   1. the release build (build/): every test;
#   2. the same tests built with clang under AddressSanitizer and
#      UndefinedBehaviorSanitizer (build-sanitize/, scripts/build-sanitized.sh),
#      all but the rendered-scene runs (vault, tumble, rings, mixed rates,
#      the distorting lens) and the session workflow (six minutes there:
#      Snakemake around renders and runs): they take minutes each under the
#      sanitizers and exercise the same code as the sample-video tests that
#      do run there (run --status-json among them); and the rolling-shutter
#      accuracy cases (RollingShutterSync: about 800 joint refinements; the
#      same code runs there in RollingShutterCameras.* and in
#      Cli.ALineTimeEstimatedBySyncIsUsedByReconstruct, sync --line-time
#      free,0 and reconstruct end to end), and the calibration-free bound
#      against its estimators (CalibrationFreeBound: 24 joint refinements;
#      the bound itself runs there in OffsetBound.*), and the refined
#      DLTs' calibration share over 12 trials (CalibrationShare: 36 searches
#      with their replicates and 12 refinements, past 13 minutes there; the
#      covariance and its drawn replicates run there in
#      CalibrationRefinement.KeepsWhatLowers... and
#      VideoPipeline.RefinedCalibrationIsReportedAndKeptOnlyWhenChecked,
#      where the refinement is kept), and the long-recording
#      clocks on 40 s pairs (Synchronise.ALongRecordingsClock...,
#      Synchronise.AClockThatDrifts...: 189 and 372 s there; FitClock.*,
#      OffsetsInWindows.* and VideoPipeline.RunInWindowsAsALongRecordingIs,
#      run --sync-span 1.5, run the same code there);
#   3. every fuzz target replayed over its corpus (fuzz/corpus), in that build.
# DLTSYNC_TESTS=release runs the first only (a quick check while working).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
if [ "${DLTSYNC_TESTS:-all}" = release ]; then exit 0; fi
scripts/build-sanitized.sh
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  LSAN_OPTIONS=suppressions="$PWD/scripts/lsan.supp" \
  ctest --test-dir build-sanitize --output-on-failure -j"$(nproc)" -E 'RenderedScenes|DistortingLens|SessionWorkflow|RollingShutterSync|CalibrationFreeBound|CalibrationShare|LongRecordingsClock|AClockThatDrifts'
scripts/fuzz.sh replay
