#!/usr/bin/env bash
# The second build: clang, AddressSanitizer and UndefinedBehaviorSanitizer
# (any report is an error), every library with libFuzzer's coverage
# instrumentation; the tests and the fuzz targets, into build-sanitize/.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f build-sanitize/CMakeCache.txt ]; then
  cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_CXX_FLAGS="-O1 -g1" -DDLTSYNC_SANITIZE=ON -DDLTSYNC_FUZZ=ON -DDLTSYNC_BUILD_BENCH=OFF
fi
cmake --build build-sanitize -j"$(nproc)"
