#!/usr/bin/env bash
# Load benchmark of the experiment server (issue 5; docs/EXPERIMENT-SIMULATE.md "Load benchmark"):
# `plavis serve` on a fresh experiment folder, N SIMULATED participants at once through the HTTP
# API (`plavis simulate --concurrency N`), then the export is checked: exactly N × trials rows,
# no (participant, session, trial) twice, nothing lost; the submit latency p50/p95/p99 comes
# from plavis simulate (POST /api/responses, each committed with fsync before the answer).
# Usage: bench/load_bench.sh BUILD_DIR [--quick]
#   full:    100 participants on the quick stimulus set, three times: paced like people (each
#            answers after the drawn presentation + response time, ~2.4 s per trial) with a
#            connection per call, the same with one persistent connection per participant as
#            browsers keep (plavis serve --threads 128), and unpaced (every participant answers as
#            fast as the server allows: a stress test of throughput)
#   --quick: 10 participants, unpaced only
set -euo pipefail
build_dir="${1:-build}"
quick="${2:-}"
plavis="$build_dir/cli/plavis"
work="${PLAVIS_BENCH_DIR:-$build_dir/bench-data}/load"
participants=100
[[ "$quick" == "--quick" ]] && participants=10
participants="${PLAVIS_LOAD_PARTICIPANTS:-$participants}"
rm -rf "$work"
mkdir -p "$work"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
"$plavis" stimuli build --quick --quiet --out "$work/stimuli"

server_pid=""
stop_server() { [[ -n "$server_pid" ]] && kill "$server_pid" 2>/dev/null && wait "$server_pid" || true; server_pid=""; }
trap stop_server EXIT

run() {  # name, server threads, extra plavis simulate options...
  local name="$1" threads="$2"; shift 2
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
  "${cmd[@]}" | tee "$work/simulate-$name.txt"
  curl -sf -H "Authorization: Bearer $admin" "http://127.0.0.1:$port/api/admin/export" \
    > "$work/export-$name.tsv"
  local stored_participants
  stored_participants=$(curl -sf -H "Authorization: Bearer $admin" \
    "http://127.0.0.1:$port/api/admin/status" | python3 -c 'import json,sys; print(json.load(sys.stdin)["participants"])')
  stop_server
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
  local rows unique sims
  rows=$(( $(wc -l < "$work/export-$name.tsv") - 1 ))
  unique=$(tail -n +2 "$work/export-$name.tsv" | cut -f1,2,4 | sort -u | wc -l)
  sims=$(tail -n +2 "$work/export-$name.tsv" | cut -f1 | sort -u | grep -c '^sim-' || true)
  echo "export: $rows rows (expected $participants × $trials = $(( participants * trials ))), $unique distinct (participant, session, trial), $sims sim-* participants, $stored_participants participants stored"
  if (( stored_participants != participants )); then
    echo "note: $(( stored_participants - participants )) participant(s) created whose creation answer was lost (POST /api/participants is not idempotent)"
  fi
  if (( rows != participants * trials || unique != rows || sims != participants )); then
    echo "FAIL: lost or duplicated responses" >&2
    exit 1
  fi
  local p99
  p99=$(sed -n 's/.*p99 \([0-9.]*\) ms.*/\1/p' "$work/simulate-$name.txt")
  echo "$name: zero lost, zero duplicated; submit p99 $p99 ms (bound 50 ms: $(awk -v p="$p99" 'BEGIN{print (p < 50) ? "met" : "NOT met"}'))"
}

if [[ "$quick" != "--quick" ]]; then
  run paced 64 --pace 1
  run paced-keepalive 128 --pace 1 --keep-alive
fi
run unpaced 64
