#!/usr/bin/env bash
# Load benchmark of the experiment server (issues 5 and 12; docs/EXPERIMENT-SIMULATE.md "Load
# benchmark"): `plavis serve` on a fresh experiment folder, N SIMULATED participants at once
# through the HTTP API (`plavis simulate --concurrency N`), then the server is stopped and the
# store is counted with `plavis export`, independently of the simulator's and the server's own
# reports: exactly N × trials rows, no (participant, session, trial) twice, as many rows as
# answers acknowledged as new. The submit latency p50/p99 (POST /api/responses, each committed
# with fsync before the answer) and, with --fetch-media, the page-asset and stimulus fetch
# latencies come from plavis simulate; the server's CPU time and peak RSS from /proc.
# Usage: bench/load_bench.sh BUILD_DIR [--quick]
#   full:    on the quick stimulus set (30 trials a participant), with the server's default 64
#            workers: 100 participants paced like people (each answers after the drawn
#            presentation + response time, ~2.4 s a trial) with a connection per call; the same
#            with one persistent connection per participant as browsers keep; 100 unpaced
#            (every participant answers as fast as the server allows: throughput); and issue
#            12's 1,000 participants at a human pace with keep-alive connections, fetching the
#            page's assets and every stimulus as the page does
#   --quick: 10 participants unpaced, and 50 keep-alive participants fetching their media on 4
#            workers at a tenth of a person's pace (idle connections ≫ workers)
#   PLAVIS_LOAD_RUNS="name ...": only these runs (paced, paced-keepalive, unpaced, keepalive-1000;
#            quick: unpaced, keepalive-quick)
set -euo pipefail
build_dir="${1:-build}"
quick="${2:-}"
plavis="$build_dir/cli/plavis"
work="${PLAVIS_BENCH_DIR:-$build_dir/bench-data}/load"
rm -rf "$work"
mkdir -p "$work"
# Every keep-alive participant is a socket on each side (the server raises its own limit).
ulimit -n "$(ulimit -Hn)" 2>/dev/null || true
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
"$plavis" stimuli build --quick --quiet --out "$work/stimuli"

server_pid=""
stop_server() { [[ -n "$server_pid" ]] && kill "$server_pid" 2>/dev/null && wait "$server_pid" || true; server_pid=""; }
trap stop_server EXIT

# The server's CPU seconds (user + system) from /proc/PID/stat.
cpu_seconds() {
  awk -v hz="$(getconf CLK_TCK)" '{ sub(/^.*\) /, ""); printf "%.2f", ($12 + $13) / hz }' "/proc/$1/stat"
}

run() {  # name, participants, server threads, extra plavis simulate options...
  local name="$1" participants="$2" threads="$3"; shift 3
  if [[ -n "${PLAVIS_LOAD_RUNS:-}" && " $PLAVIS_LOAD_RUNS " != *" $name "* ]]; then return; fi
  local exp="$work/exp-$name"
  "$plavis" experiment init "$exp" --stimuli "$work/stimuli" >/dev/null
  # The log exists before the server starts (the backgrounded redirect may open it late, and a
  # sed on a missing file would end this script under set -e).
  : > "$work/serve-$name.log"
  "$plavis" serve "$exp" --port 0 --threads "$threads" 2>>"$work/serve-$name.log" &
  server_pid=$!
  local port="" admin=""
  for _ in $(seq 100); do
    port=$(sed -n 's|.*listening on http://127.0.0.1:\([0-9]*\)/.*|\1|p' "$work/serve-$name.log")
    admin=$(sed -n 's|.*admin token: \([0-9a-f]*\).*|\1|p' "$work/serve-$name.log")
    [[ -n "$port" && -n "$admin" ]] && break
    sleep 0.1
  done
  [[ -n "$port" ]] || { cat "$work/serve-$name.log" >&2; exit 1; }
  local cmd=("$plavis" simulate --server "http://127.0.0.1:$port" --participants "$participants"
             --concurrency "$participants" --seed 20050704 "$@")
  echo "== $name: plavis serve --threads $threads; ${cmd[*]}"
  echo "uptime before: $(uptime)"
  local cpu0 t0 t1 cpu1
  cpu0=$(cpu_seconds "$server_pid")
  t0=$(date +%s.%N)
  "${cmd[@]}" | tee "$work/simulate-$name.txt"
  t1=$(date +%s.%N)
  cpu1=$(cpu_seconds "$server_pid")
  echo "uptime after: $(uptime)"
  local peak_rss
  peak_rss=$(awk '/^VmHWM:/ { printf "%.1f", $2 / 1024 }' "/proc/$server_pid/status")
  echo "server: $(awk -v a="$cpu0" -v b="$cpu1" -v t0="$t0" -v t1="$t1" 'BEGIN { printf "%.2f CPU s over %.2f s (%.0f %% of one core)", b - a, t1 - t0, 100 * (b - a) / (t1 - t0) }'), peak RSS $peak_rss MiB; $(grep -m1 'workers;' "$work/serve-$name.log" | sed 's/^plavis serve: //')"
  stop_server
  grep -m1 'stopped;' "$work/serve-$name.log" | sed 's/^plavis serve: /server: /' || true
  # The store as the lab reads it, after the server is gone.
  "$plavis" export "$exp" --out "$work/export-$name.tsv" 2>/dev/null
  # Trials per participant from the design and the manifest: practice + every stimulus of the
  # session's condition, over the sessions.
  local trials
  trials=$(python3 - "$exp" <<'EOF'
import json, sys, os
exp = sys.argv[1]
d = json.load(open(os.path.join(exp, "experiment.json")))
m = json.load(open(os.path.join(exp, d["stimulus_set"], "manifest.json")))
files = [f for f in m["files"] if f["container"] == d.get("container", "mp4")]
n = 0
for s in d["sessions"]:
    conds = s.get("conditions", [s.get("condition")])
    n += s.get("practice", 0) + sum(f["condition"] in conds for f in files)
print(n)
EOF
)
  local rows unique sims sent acked duplicates expected
  rows=$(( $(wc -l < "$work/export-$name.tsv") - 1 ))
  unique=$(tail -n +2 "$work/export-$name.tsv" | cut -f1,2,4 | sort -u | wc -l)
  sims=$(tail -n +2 "$work/export-$name.tsv" | cut -f1 | sort -u | grep -c '^sim-' || true)
  sent=$(sed -n 's/.*submit latency (POST \/api\/responses, \([0-9]*\) calls).*/\1/p' "$work/simulate-$name.txt")
  acked=$(sed -n 's/.*responses submitted: \([0-9]*\) new, \([0-9]*\) duplicates.*/\1/p' "$work/simulate-$name.txt")
  duplicates=$(sed -n 's/.*responses submitted: \([0-9]*\) new, \([0-9]*\) duplicates.*/\2/p' "$work/simulate-$name.txt")
  expected=$(( participants * trials ))
  echo "answers: $sent sent (answered POSTs), $acked acknowledged as new + $duplicates as duplicates; export: $rows rows stored (expected $participants × $trials = $expected), $unique distinct (participant, session, trial), $sims sim-* participants; lost $(( expected - unique )), duplicated $(( rows - unique ))"
  if (( rows != expected || unique != rows || sims != participants || acked != rows )); then
    echo "FAIL: lost, duplicated or unacknowledged responses" >&2
    exit 1
  fi
  local p99
  p99=$(sed -n 's/.*submit latency.*p99 \([0-9.]*\) ms.*/\1/p' "$work/simulate-$name.txt")
  echo "$name: zero lost, zero duplicated; submit p99 $p99 ms (bound 50 ms: $(awk -v p="$p99" 'BEGIN{print (p < 50) ? "met" : "NOT met"}'))"
}

if [[ "$quick" != "--quick" ]]; then
  run paced 100 64 --pace 1
  run paced-keepalive 100 64 --pace 1 --keep-alive
  run unpaced 100 64
  run keepalive-1000 1000 64 --pace 1 --keep-alive --fetch-media
else
  run unpaced 10 64
  run keepalive-quick 50 4 --pace 0.1 --keep-alive --fetch-media
fi
