#!/usr/bin/env bash
# Installs the Debian 12 packages plavis needs, from bash alone (a minimal Debian has no
# compiler, make, cmake or pkg-config). Idempotent: does nothing when everything is present.
# Needs root (or sudo). Four profiles, each a superset of the one before:
#   scripts/install-deps.sh --analysis  the toolchain and the five header packages of the
#                                      analysis-only build (the demo's first reports)
#   scripts/install-deps.sh --demo   what `plavis` needs to build and run (bash run.sh demo)
#   scripts/install-deps.sh          + the test suite's tools: GoogleTest, ffprobe, the browser
#                                      test's chromium and Node.js (bash run.sh test)
#   scripts/install-deps.sh --bench  + what the benchmarks compare against (base R, hyperfine)
# and, beside them, --fuzz: the demo's packages + Clang with libFuzzer (bash run.sh fuzz).
set -euo pipefail

profile=test
case "${1:-}" in
  --analysis) profile=analysis ;;
  --demo) profile=demo ;;
  --bench) profile=bench ;;
  --fuzz) profile=fuzz ;;
  "" | --test) ;;
  *) echo "usage: scripts/install-deps.sh [--analysis|--demo|--test|--bench|--fuzz]" >&2; exit 2 ;;
esac

packages=(
  build-essential cmake                                   # toolchain
  libeigen3-dev                                           # linear algebra
  libboost-dev                                            # Boost.Math distributions (headers)
  nlohmann-json3-dev                                      # JSON
  libcli11-dev                                            # command line
  libpng-dev                                              # PNG images (previews, frames)
)
if [[ $profile != analysis ]]; then
  packages+=(
    pkg-config git ca-certificates                        # toolchain
    libboost-math-dev                                     # Boost.Math
    libosmesa6-dev libegl1-mesa-dev libgl-dev             # offscreen OpenGL (OSMesa, EGL)
    libsndfile1-dev                                       # WAV in and out
    libavformat-dev libavcodec-dev libavutil-dev          # MP4 / WebM muxing and decoding
    libswscale-dev libswresample-dev                      # RGB → yuv420p, audio resampling
    libespeak-ng-dev espeak-ng-data                       # the virtual speaker's voice
    libopencv-core-dev libopencv-imgproc-dev              # the tracker's image processing:
    libopencv-imgcodecs-dev libopencv-videoio-dev         #   only the OpenCV modules used
    libsqlite3-dev                                        # the experiment's response store
    libcpp-httplib-dev libssl-dev zlib1g-dev libbrotli-dev  # the HTTP server (+ its pkg-config deps)
  )
fi
if [[ $profile == fuzz ]]; then
  packages+=(clang libclang-rt-14-dev llvm)                # libFuzzer, sanitizers, symbolizer
fi
if [[ $profile == test || $profile == bench ]]; then
  packages+=(
    ffmpeg                                                # ffprobe: tests check files independently
    libgtest-dev libgmock-dev                             # tests
    libbenchmark-dev                                      # micro-benchmarks (their --quick run is a test)
    time util-linux                                       # /usr/bin/time, taskset (benchmarks)
    curl python3                                          # the load benchmark's checks of the export
    chromium nodejs                                       # the browser test (playwright-core from npm)
  )
fi
if [[ $profile == bench ]]; then
  packages+=(r-base-core hyperfine)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
# npm: Debian's package, unless a Node.js distribution that brings its own npm is installed.
if [[ $profile == test || $profile == bench ]] && ! command -v npm >/dev/null 2>&1; then
  if ! dpkg-query -W -f='${Status}' npm 2>/dev/null | grep -q "install ok installed"; then
    missing+=(npm)
  fi
fi
if [[ ${#missing[@]} -eq 0 ]]; then
  exit 0
fi

echo "install-deps ($profile): installing ${missing[*]}" >&2
sudo=""
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
    echo "install-deps: need root to install: ${missing[*]}" >&2; exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
# The package lists are fetched once an hour at most (run.sh demo installs in two steps).
if [[ -z $(find /var/lib/apt/lists -maxdepth 1 -name '*_Packages*' -mmin -60 2>/dev/null) ]]; then
  $sudo apt-get update -qq
fi
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
