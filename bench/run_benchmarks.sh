#!/usr/bin/env bash
# Benchmarks of docs/BENCHMARKS.md. Usage: bench/run_benchmarks.sh BUILD_DIR [--quick]
#   --quick: 10^5 rows instead of 10^7 (a smoke run; the figures of the docs use the full size)
set -euo pipefail
build_dir="${1:-build}"
quick="${2:-}"
plavis="$build_dir/cli/plavis"
work="${PLAVIS_BENCH_DIR:-$build_dir/bench-data}"
mkdir -p "$work"
rows=10000000
[[ "$quick" == "--quick" ]] && rows=100000
# 558 trials per participant (3 sessions × 186) plus 12 practice trials.
participants=$(( (rows + 569) / 570 ))
log="$work/log-$rows.tsv"
if [[ ! -f "$log" ]]; then
  echo "generating $log ($participants simulated participants)" >&2
  "$plavis" analyze simulate-log --out "$log" --participants "$participants"
fi
lines=$(( $(wc -l < "$log") - 1 ))
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "log: $log, $lines rows, $(du -h "$log" | cut -f1)"

echo "== Google Benchmark micro-benchmarks"
"$build_dir/bench/analysis_bench" --benchmark_min_time=0.2

measure() {  # name, command...: median wall time of 3 runs, and peak RSS
  local name="$1"; shift
  local times=() rss=0
  for i in 1 2 3; do
    /usr/bin/time -f "%e %M" -o "$work/time.txt" "$@" >/dev/null 2>"$work/stderr.txt" || { cat "$work/stderr.txt" >&2; return 1; }
    read -r t m < "$work/time.txt"
    times+=("$t"); (( m > rss )) && rss=$m
  done
  local median
  median=$(printf '%s\n' "${times[@]}" | sort -g | sed -n 2p)
  echo "$name: median ${median}s of (${times[*]}), peak RSS ${rss} KiB"
  eval "${name//[^a-zA-Z0-9_]/_}_seconds=$median"
}

echo "== plavis analyze log (one core: the command is single-threaded)"
measure plavis taskset -c 0 "$plavis" analyze log "$log" --json --quiet --bootstrap 100
echo "plavis rows/s: $(awk -v n="$lines" -v t="$plavis_seconds" 'BEGIN{printf "%.3g", n/t}')"
measure plavis_read_only taskset -c 0 "$plavis" analyze log "$log" --json --quiet --bootstrap 100 --by condition

if command -v Rscript >/dev/null 2>&1; then
  echo "== base R (bench/analyze_log.R), same log, same run"
  measure R taskset -c 0 Rscript bench/analyze_log.R "$log"
  echo "ratio R / plavis: $(awk -v a="$R_seconds" -v b="$plavis_seconds" 'BEGIN{printf "%.1f", a/b}')"
else
  echo "Rscript not found: install r-base-core (bash run.sh bench does) for the comparison"
fi
