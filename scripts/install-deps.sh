#!/usr/bin/env bash
# Installs every Debian 12 package plavis needs to build, test and benchmark, from bash alone
# (a minimal Debian has no compiler, make, cmake or pkg-config). Idempotent: does nothing when
# everything is present. Needs root (or sudo).
#   scripts/install-deps.sh          build + test dependencies
#   scripts/install-deps.sh --bench  also what the benchmarks compare against (base R, hyperfine)
set -euo pipefail

packages=(
  build-essential cmake pkg-config git ca-certificates   # toolchain
  libeigen3-dev                                           # linear algebra
  libboost-dev libboost-math-dev                          # Boost.Math distributions
  nlohmann-json3-dev                                      # JSON
  libcli11-dev                                            # command line
  libpng-dev                                              # PNG images (previews, frames)
  libosmesa6-dev libegl1-mesa-dev libgl-dev               # offscreen OpenGL (OSMesa, EGL)
  libsndfile1-dev                                         # WAV in and out
  libavformat-dev libavcodec-dev libavutil-dev            # MP4 / WebM muxing and decoding
  libswscale-dev libswresample-dev                        # RGB → yuv420p, audio resampling
  libespeak-ng-dev espeak-ng-data                         # the virtual speaker's voice
  libopencv-dev                                           # the tracker: video decoding, images, filtering (OpenCV 4.6)
  ffmpeg                                                  # ffprobe: tests check files independently
  libsqlite3-dev                                          # the experiment's response store
  libcpp-httplib-dev libssl-dev zlib1g-dev libbrotli-dev  # the experiment's HTTP server (+ its pkg-config deps)
  libgtest-dev libgmock-dev                               # tests
  libbenchmark-dev                                        # micro-benchmarks
  time util-linux                                         # /usr/bin/time, taskset (benchmarks)
  curl python3                                            # the load benchmark's checks of the export
  chromium nodejs                                         # the browser test (playwright-core from npm)
)
if [[ "${1:-}" == "--bench" ]]; then
  packages+=(r-base-core hyperfine)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
# npm: Debian's package, unless a Node.js distribution that brings its own npm is installed.
if ! command -v npm >/dev/null 2>&1; then
  if ! dpkg-query -W -f='${Status}' npm 2>/dev/null | grep -q "install ok installed"; then
    missing+=(npm)
  fi
fi
if [[ ${#missing[@]} -eq 0 ]]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
sudo=""
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
    echo "install-deps: need root to install: ${missing[*]}" >&2; exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
