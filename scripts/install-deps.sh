#!/usr/bin/env bash
# Installs the Debian packages dltsync builds and tests with (Debian 12).
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
  build-essential cmake ninja-build pkg-config clang llvm clang-format time \
  libeigen3-dev libceres-dev libcli11-dev nlohmann-json3-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  libavformat-dev libavcodec-dev libswscale-dev libavutil-dev libapriltag-dev \
  libopencv-dev libopencv-contrib-dev libcairo2-dev libtoml11-dev libjs-three libjs-chart.js \
  ffmpeg chromium snakemake poppler-utils
