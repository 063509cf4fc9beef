#!/usr/bin/env bash
# The one entry point that needs nothing but bash on a fresh Debian 12 machine:
#   bash run.sh demo    the demo: first the analysis-only plavis (a minute to install, a minute
#                       to build) and the thesis's reports, then what the rest needs, `plavis`
#                       alone, and the rest of the demo
#   bash run.sh test    install what is missing (test tools too), build everything, run ctest
#   bash run.sh bench   install what is missing (with base R), build, run the benchmarks
#   bash run.sh build   install what is missing, build everything
#   bash run.sh fuzz [SECONDS]   build the libFuzzer harnesses with Clang (BUILD-fuzz) and run
#                       each for SECONDS (default 60) from its committed corpus
#   bash run.sh sanitize [CTEST ARGS]   build everything with AddressSanitizer and
#                       UndefinedBehaviorSanitizer (BUILD-sanitize) and run the test suite
#   bash run.sh sanitize --inputs   the same for the readers of outside input alone (core,
#                       analysis, labels, designs, the fuzz replays): what CI runs
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
what="${1:-demo}"
shift || true

build_dir="${PLAVIS_BUILD_DIR:-build}"
jobs="$(nproc 2>/dev/null || echo 2)"

case "$what" in
  demo)
    # The first reports within minutes of a fresh machine (docs/BENCHMARKS.md): the
    # analysis-only build needs the toolchain and five header packages, and compiles in about
    # a minute.
    bash scripts/install-deps.sh --analysis
    cmake -S . -B "${build_dir}-analysis" -DCMAKE_BUILD_TYPE=Release \
      -DPLAVIS_ANALYSIS_ONLY=ON >/dev/null
    cmake --build "${build_dir}-analysis" -j "$jobs" --target plavis
    bash scripts/demo.sh "${build_dir}-analysis" "$@" --part analysis
    echo "== run.sh demo: the first reports are written, ${SECONDS} s after the start; now the rest"
    bash scripts/install-deps.sh --demo ;;
  bench) bash scripts/install-deps.sh --bench ;;
  test|build) bash scripts/install-deps.sh ;;
  fuzz)
    bash scripts/install-deps.sh --fuzz
    CXX=clang++ cmake -S . -B "${build_dir}-fuzz" -DCMAKE_BUILD_TYPE=Release -DPLAVIS_FUZZ=ON \
      -DPLAVIS_BUILD_TESTS=OFF -DPLAVIS_BUILD_BENCH=OFF >/dev/null
    cmake --build "${build_dir}-fuzz" -j "$jobs" --target plavis_fuzzers
    exec bash scripts/fuzz.sh "${build_dir}-fuzz" "$@" ;;
  sanitize)
    bash scripts/install-deps.sh
    cmake -S . -B "${build_dir}-sanitize" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DPLAVIS_SANITIZE=address,undefined -DPLAVIS_BUILD_TESTS=ON -DPLAVIS_BUILD_BENCH=OFF >/dev/null
    if [[ "${1:-}" == "--inputs" ]]; then
      # The whole suite takes about 65 minutes of both cores under the sanitizers
      # (docs/TESTING.md); CI runs the readers of outside input: these binaries, by label.
      shift
      inputs=(core_tests analysis_tests corpora_labels_tests experiment_design_tests
        fuzz_replay_response_log fuzz_replay_log_summary fuzz_replay_count_table
        fuzz_replay_textgrid fuzz_replay_design_json fuzz_replay_manifest fuzz_replay_trajectory)
      cmake --build "${build_dir}-sanitize" -j "$jobs" --target "${inputs[@]}"
      labels="$(IFS='|'; echo "${inputs[*]}")"
      set -- -L "^(${labels})\$" "$@"
    else
      cmake --build "${build_dir}-sanitize" -j "$jobs"
    fi
    root="$(pwd)"
    cd "${build_dir}-sanitize"
    # Every report is an error; leaks too. Child processes (plavis run by the tests) inherit it.
    export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
    export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
    # Leaks inside third-party libraries only, each documented in the file.
    export LSAN_OPTIONS="suppressions=${root}/scripts/lsan.supp:print_suppressions=0"
    exec ctest --output-on-failure -j "$jobs" --timeout 3000 "$@" ;;
  *) echo "usage: bash run.sh demo|test|bench|build|fuzz|sanitize" >&2; exit 2 ;;
esac

if [[ "$what" == demo ]]; then
  # The demo needs only the executable: no test suite, no benchmarks (and not their packages).
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DPLAVIS_BUILD_TESTS=OFF \
    -DPLAVIS_BUILD_BENCH=OFF >/dev/null
  cmake --build "$build_dir" -j "$jobs" --target plavis
else
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DPLAVIS_BUILD_TESTS=ON \
    -DPLAVIS_BUILD_BENCH=ON >/dev/null
  cmake --build "$build_dir" -j "$jobs"
fi

case "$what" in
  demo) bash scripts/demo.sh "$build_dir" "$@" --part rest ;;
  test) cd "$build_dir" && ctest --output-on-failure -j "$jobs" "$@" ;;
  bench) bash bench/run_benchmarks.sh "$build_dir" "$@" ;;
  build) ;;
esac
