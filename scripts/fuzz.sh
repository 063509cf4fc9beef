#!/usr/bin/env bash
# Runs every libFuzzer harness of a PLAVIS_FUZZ build (bash run.sh fuzz builds it) for SECONDS
# each, from its committed seed corpus (tests/fuzz/corpus/NAME, read only) and a working corpus
# of its own (BUILD/corpus/NAME, kept between runs). Prints one line per harness (executions,
# executions per second, new inputs, result) and writes BUILD/fuzz-summary.tsv. A crash, a
# sanitizer report, a leak, a timeout (10 s per input) or an out-of-memory (2 GB) leaves its
# input in BUILD/artifacts/ and makes the script exit 1: add it to the harness's corpus (the
# test suite replays every file there) once the bug is fixed.
# PLAVIS_FUZZ_SUMMARY names another summary file (to run two sets of harnesses at once).
# PLAVIS_FUZZ_RUNS=N stops each harness after N executions if that comes first (the figures of
# docs/BENCHMARKS.md: at least 10^6 executions per harness).
# PLAVIS_FUZZ_MAX_LEN=N caps the inputs at N bytes (longer corpus files are read truncated):
# log_summary's cost grows with the log, and 1024 bytes keep 95 % of its coverage.
# Usage: scripts/fuzz.sh BUILD_DIR [SECONDS] [HARNESS...]
set -euo pipefail
build_dir="${1:?usage: scripts/fuzz.sh BUILD_DIR [SECONDS] [HARNESS...]}"
seconds="${2:-60}"
shift 2 || shift $#
[[ "$seconds" =~ ^[1-9][0-9]*$ ]] || { echo "scripts/fuzz.sh: SECONDS must be a positive integer, not '$seconds'" >&2; exit 2; }
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
harnesses=("$@")
if [[ ${#harnesses[@]} -eq 0 ]]; then
  for dir in "$root"/tests/fuzz/corpus/*/; do harnesses+=("$(basename "$dir")"); done
fi
mkdir -p "$build_dir/artifacts"
summary="${PLAVIS_FUZZ_SUMMARY:-$build_dir/fuzz-summary.tsv}"
printf 'harness\tseconds\texecutions\texec_per_s\tcorpus_added\tresult\n' >"$summary.tmp"
failed=0
for name in "${harnesses[@]}"; do
  exe="$build_dir/tests/fuzz/fuzz_$name"
  [[ -x "$exe" ]] || { echo "scripts/fuzz.sh: no harness $exe (build target plavis_fuzzers)" >&2; exit 2; }
  work="$build_dir/corpus/$name"
  mkdir -p "$work"
  log="$build_dir/fuzz-$name.log"
  echo "== fuzz_$name for $seconds s" >&2
  before=$(find "$work" -type f | wc -l)
  rc=0
  runs=()
  [[ -n "${PLAVIS_FUZZ_RUNS:-}" ]] && runs=(-runs="$PLAVIS_FUZZ_RUNS")
  [[ -n "${PLAVIS_FUZZ_MAX_LEN:-}" ]] && runs+=(-max_len="$PLAVIS_FUZZ_MAX_LEN")
  ASAN_OPTIONS="detect_leaks=1" "$exe" -max_total_time="$seconds" "${runs[@]}" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$build_dir/artifacts/$name-" \
    "$work" "$root/tests/fuzz/corpus/$name" >"$log" 2>&1 || rc=$?
  after=$(find "$work" -type f | wc -l)
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  result=ok
  if [[ $rc -ne 0 ]]; then
    result="FAILED (exit $rc; see $log and $build_dir/artifacts/)"
    failed=1
    grep -m 3 -E "ERROR|SUMMARY|uncaught|deadly signal" "$log" >&2 || true
  fi
  printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$seconds" "${runs:-?}" "${speed:-?}" \
    "$((after - before))" "$result" | tee -a "$summary.tmp"
done
mv "$summary.tmp" "$summary"
echo "wrote $summary" >&2
exit $failed
