#!/usr/bin/env bash
# Configures (once) and builds build/ (Release), on all cores: every target
# (tests, benchmarks), or only the targets named (scripts/build.sh dltsync).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
if [ $# -gt 0 ]; then
  cmake --build build -j"$(nproc)" --target "$@"
else
  cmake --build build -j"$(nproc)"
fi
