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
# Two logs of the same size: (a) the design of experiment I for ever more participants (each
# 3 sessions × 186 trials + 4 practice each = 570 rows), (b) the 17 participants of the thesis
# repeating their sessions, a fixed design, to show memory that does not grow with rows.
participants=$(( (rows + 569) / 570 ))
repeats=$(( (rows + 17 * 570 - 1) / (17 * 570) ))
log="$work/log-$rows.tsv"
fixed="$work/fixed-$rows.tsv"
[[ -f "$log" ]] || "$plavis" analyze simulate-log --out "$log" --participants "$participants"
[[ -f "$fixed" ]] || "$plavis" analyze simulate-log --out "$fixed" --participants 17 --repeat "$repeats"
lines=$(( $(wc -l < "$log") - 1 ))
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "log (a): $log, $lines rows, $participants participants, $(du -h "$log" | cut -f1)"
echo "log (b): $fixed, $(( $(wc -l < "$fixed") - 1 )) rows, 17 participants × $repeats repeats"

echo "== Google Benchmark micro-benchmarks"
min_time=0.5
[[ "$quick" == "--quick" ]] && min_time=0.02
"$build_dir/bench/analysis_bench" --benchmark_min_time="$min_time"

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

echo "== plavis analyze log, default options (2000 bootstrap replicates), pinned to one core"
measure plavis taskset -c 0 "$plavis" analyze log "$log" --json --quiet
echo "plavis rows/s (a): $(awk -v n="$lines" -v t="$plavis_seconds" 'BEGIN{printf "%.3g", n/t}')"
measure plavis_fixed taskset -c 0 "$plavis" analyze log "$fixed" --json --quiet
small="$work/fixed-small.tsv"
head -n 1000001 "$fixed" > "$small"
measure plavis_fixed_1e6 taskset -c 0 "$plavis" analyze log "$small" --json --quiet

if command -v Rscript >/dev/null 2>&1; then
  echo "== base R (bench/analyze_log.R) on log (a), same run, one core"
  measure R taskset -c 0 Rscript bench/analyze_log.R "$log"
  echo "ratio R / plavis: $(awk -v a="$R_seconds" -v b="$plavis_seconds" 'BEGIN{printf "%.1f", a/b}')"
else
  echo "Rscript not found: install r-base-core (bash run.sh bench does) for the comparison"
fi

# The full report (--out: summary.json, report.html, figures/, confusion/) with default options
# at 10^6 rows, where fixed costs count: log (c), an online study of 1,792
# participants (570 rows each), and (b'); the same run as R's on (c). In --quick mode, (c) has
# the size of (a) and R is not run again.
echo "== plavis analyze log --out (the full report, default options), 10^6 rows, one core"
many_participants=1792
[[ "$quick" == "--quick" ]] && many_participants=$participants
many="$work/many-$many_participants.tsv"
[[ -f "$many" ]] || "$plavis" analyze simulate-log --out "$many" --participants "$many_participants"
echo "log (c): $many, $(( $(wc -l < "$many") - 1 )) rows, $many_participants participants"
measure report_c taskset -c 0 "$plavis" analyze log "$many" --out "$work/report-c" --quiet
measure report_b1e6 taskset -c 0 "$plavis" analyze log "$small" --out "$work/report-b1e6" --quiet
# plavis runs analyze with core and analysis only; plavis-suite, which it hands the other
# commands to, loads the whole suite's shared libraries (cli/CMakeLists.txt): their cost.
suite="$build_dir/cli/plavis-suite"
runs=20
[[ "$quick" == "--quick" ]] && runs=3
start_up() {  # name, command...: mean wall time of `runs` runs, in ms
  local name="$1"; shift
  local start end
  start=$(date +%s%N)
  for i in $(seq "$runs"); do "$@" >/dev/null 2>&1; done
  end=$(date +%s%N)
  echo "$name: $(( (end - start) / runs / 1000000 )) ms per run (mean of $runs)"
}
start_up "start-up, plavis analyze --help" taskset -c 0 "$plavis" analyze --help
if [[ -x "$suite" ]]; then
  start_up "start-up, plavis-suite analyze --help" taskset -c 0 "$suite" analyze --help
  measure report_c_suite taskset -c 0 "$suite" analyze log "$many" --out "$work/report-c-suite" --quiet
fi
if [[ "$quick" != "--quick" ]] && command -v Rscript >/dev/null 2>&1; then
  measure R_c taskset -c 0 Rscript bench/analyze_log.R "$many"
  echo "ratio R / plavis on (c), the full report: $(awk -v a="$R_c_seconds" -v b="$report_c_seconds" 'BEGIN{printf "%.1f", a/b}')"
fi

echo "== plavis model build (68 visemes of the virtual speaker), one core"
session="$work/speaker-session"
[[ -d "$session" ]] || "$plavis" speaker synth --out "$session" --quiet
measure model_build taskset -c 0 "$plavis" model build "$session" --out "$work/speaker-model" --quiet
echo "model build_seconds (inside the command, reading and writing excluded): $(grep -o '"build_seconds": [0-9.e-]*' "$work/speaker-model/build-report.json" | cut -d' ' -f2)"

echo "== stimuli: renderers (384 × 576) and encoders, one thread, pinned to one core"
LP_NUM_THREADS=1 taskset -c 0 "$build_dir/bench/stimuli_bench" --benchmark_min_time="$min_time"

model="$work/speaker-model"
if [[ "$quick" == "--quick" ]]; then
  echo "== plavis stimuli build --quick, both cores"
  set_args=(--quick)
else
  echo "== plavis stimuli build: experiment I (558 MP4 + the cross-fade), both cores"
  set_args=()
fi
measure stimuli_build "$plavis" stimuli build "${set_args[@]}" --model "$model" --out "$work/stimuli-set" --quiet
"$plavis" stimuli build "${set_args[@]}" --model "$model" --out "$work/stimuli-set" --quiet --json
echo "files: $(( $(wc -l < "$work/stimuli-set/manifest.tsv") - 1 )) in the manifest"

echo "== plavis track: a sentence of the virtual speaker (384 × 576, 50 Hz), end to end, one core"
# Decoding, filtering, fitting and writing, as a user runs it: wall time of the whole command
# (process start, model loading and calibration included) over the frames tracked.
if [[ ! -d "$model/appearance/beads" ]]; then
  "$plavis" appearance build "$session" --model "$model" --look beads --quiet >/dev/null
fi
take="$work/track-take"
[[ -d "$take" ]] || "$plavis" speaker record --sentence 1 --model "$model" --look beads --out "$take" 2>/dev/null
track_frames=()
[[ "$quick" == "--quick" ]] && track_frames=(--max-frames 10)
for kind in la_lin tex_lin la_cst tex_cst; do
  track_cmd=(taskset -c 0 "$plavis" track "$take/natural.mp4" --model "$model" --look beads
    --appearance "$kind" --calibration "$take/calibration" --quiet --json
    --out "$work/track-$kind.tsv" "${track_frames[@]}")
  measure "track_$kind" "${track_cmd[@]}"
  "${track_cmd[@]}" > "$work/track-$kind.json"
  frames=$(sed -n 's/^ *"frames": *\([0-9]*\).*/\1/p' "$work/track-$kind.json")
  seconds_var="track_${kind}_seconds"
  echo "track $kind: $frames frames, $(awk -v n="$frames" -v t="${!seconds_var}" 'BEGIN{printf "%.1f", n/t}') frames/s (whole command); evaluations per frame: $(tr -d ' \n' < "$work/track-$kind.json" | grep -o '"evals_per_frame":{[^}]*}' | cut -d: -f2-)"
done

echo "== experiment server: SIMULATED participants at once, submit latency (bench/load_bench.sh)"
bash "$(dirname "$0")/load_bench.sh" "$build_dir" $quick
