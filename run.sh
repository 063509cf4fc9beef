#!/usr/bin/env bash
# The one entry point that needs nothing but bash on a fresh Debian 12 machine:
#   bash run.sh demo    install what is missing, build, run the demo on the embedded default
#   bash run.sh test    install what is missing, build, run the whole test suite (ctest)
#   bash run.sh bench   install what is missing (with base R), build, run the benchmarks
#   bash run.sh build   install what is missing, build only
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
what="${1:-demo}"
shift || true

case "$what" in
  bench) bash scripts/install-deps.sh --bench ;;
  demo|test|build) bash scripts/install-deps.sh ;;
  *) echo "usage: bash run.sh demo|test|bench|build" >&2; exit 2 ;;
esac

build_dir="${PLAVIS_BUILD_DIR:-build}"
jobs="$(nproc 2>/dev/null || echo 2)"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" -j "$jobs"

case "$what" in
  demo) bash scripts/demo.sh "$build_dir" "$@" ;;
  test) cd "$build_dir" && ctest --output-on-failure -j "$jobs" "$@" ;;
  bench) bash bench/run_benchmarks.sh "$build_dir" "$@" ;;
  build) ;;
esac
