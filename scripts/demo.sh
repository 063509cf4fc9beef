#!/usr/bin/env bash
# The demo on the embedded default: what a researcher sees first.
#   1. the thesis's own aggregated confusion matrices (table 5.3): measures, features, trees,
#      pooled Sumby-Pollack → demo-out/thesis/report.html
#   2. a simulated experiment-I log (17 virtual participants, labelled "sim-") through the
#      whole log analysis → demo-out/simulated/report.html
#   3. the virtual speaker filmed by the virtual studio, and its shape model built from the
#      labels → demo-out/speaker-model/build-report.html
#   4. the stimuli of experiment I from the virtual speaker (558 MP4 files: nil, natural, plf),
#      and one utterance recorded and rendered → demo-out/stimuli/manifest.tsv
#   5. the experiment served (plavis serve), 17 SIMULATED participants answering through the
#      HTTP API, the response log exported and analysed → demo-out/experiment/report/report.html
# Usage: scripts/demo.sh BUILD_DIR [--quick] [--part all|analysis|rest]
#   --part analysis runs steps 1-2 only (they need only the analysis-only build of plavis, which
#   is what `bash run.sh demo` builds first), --part rest the others; the default is all.
set -euo pipefail
build_dir="${1:-build}"
shift || true
quick=""
part=all
while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) quick=--quick ;;
    --part)
      part="${2:-}"
      shift || true ;;
    *) echo "usage: scripts/demo.sh BUILD_DIR [--quick] [--part all|analysis|rest]" >&2; exit 2 ;;
  esac
  shift
done
case "$part" in
  all | analysis | rest) ;;
  *) echo "scripts/demo.sh: --part must be all, analysis or rest, not '$part'" >&2; exit 2 ;;
esac
plavis="$build_dir/cli/plavis"
out="${PLAVIS_DEMO_OUT:-demo-out}"
mkdir -p "$out"
source "$(dirname "$0")/demo-index.sh"
bootstrap=2000
[[ "$quick" == "--quick" ]] && bootstrap=200

if [[ $part != rest ]]; then
  echo "== [${SECONDS} s] plavis analyze tables (thesis table 5.3, embedded)"
  "$plavis" analyze tables --out "$out/thesis" --bootstrap "$bootstrap"
  "$plavis" analyze counts corpora/data/thesis-table5.3-plf.tsv

  echo "== [${SECONDS} s] plavis analyze simulate-log + analyze log (17 simulated participants)"
  "$plavis" analyze simulate-log --out "$out/simulated-log.tsv" --participants 17
  "$plavis" analyze log "$out/simulated-log.tsv" --out "$out/simulated" --bootstrap "$bootstrap"
  write_index "$out"
  echo "== [${SECONDS} s] first reports: $out/thesis/report.html and $out/simulated/report.html"
fi
[[ $part == analysis ]] && exit 0

echo "== [${SECONDS} s] plavis speaker synth + model build (the virtual speaker's session, thesis chapter 1)"
"$plavis" speaker synth --out "$out/speaker-session"
"$plavis" model build "$out/speaker-session" --out "$out/speaker-model"
"$plavis" model show "$out/speaker-model" --param jaw1 --sigma 2 --out "$out/jaw1-nomogram.png"

echo "== [${SECONDS} s] plavis speaker record + render (an utterance, its ground truth as a point-light video)"
"$plavis" speaker record aba --model "$out/speaker-model" --out "$out/take-aba"
"$plavis" render "$out/take-aba/ground_truth.tsv" --model "$out/speaker-model" --style plf \
  --audio "$out/take-aba/speech.wav" --out "$out/take-aba/plf.mp4"

if [[ "$quick" == "--quick" ]]; then
  echo "== [${SECONDS} s] plavis stimuli build --quick (a × {b, g} × 2 SNRs + McGurk, every condition)"
  "$plavis" stimuli build --quick --model "$out/speaker-model" --out "$out/stimuli"
else
  echo "== [${SECONDS} s] plavis stimuli build (experiment I: 186 stimuli × nil, natural, plf = 558 MP4)"
  "$plavis" stimuli build --model "$out/speaker-model" --out "$out/stimuli"
fi

echo "== [${SECONDS} s] plavis appearance build + track + evaluate (thesis chapters 2-4)"
"$plavis" appearance build "$out/speaker-session" --model "$out/speaker-model" --look beads --quiet
tracking="$out/tracking"
mkdir -p "$tracking"
kinds=(tex_lin tex_cst la_lin)
t0=$(sed -n 's/.*"t0_s": *\([-0-9.e]*\).*/\1/p' "$out/take-aba/take.json")
tracks=()
for kind in "${kinds[@]}" la_cst; do
  "$plavis" track "$out/take-aba/natural.mp4" --model "$out/speaker-model" --appearance "$kind" \
    --calibration "$out/take-aba/calibration" --start-time "$t0" --quiet \
    --out "$tracking/aba-$kind.tsv"
  tracks+=(--track "$kind=$tracking/aba-$kind.tsv")
done
"$plavis" render "$tracking/aba-tex_lin.tsv" --model "$out/speaker-model" --style plf \
  --audio "$out/take-aba/speech.wav" --out "$tracking/aba-tex_lin.mp4"
"$plavis" evaluate --truth "$out/take-aba/ground_truth.tsv" --model "$out/speaker-model" \
  "${tracks[@]}" --labels "$out/take-aba/speech.TextGrid" --out "$tracking/aba-evaluation"

# Experiment II (thesis 5.5): every VCV's natural video tracked with tex_lin, tex_cst and
# la_lin, rendered as point-light faces beside the ground truth, at SNR −24, −18 and 0 dB.
exp2="$out/experiment2"
rm -rf "$exp2"
mkdir -p "$exp2/takes"
vowels=(a i u)
consonants=(b d g v z Z R l m n)
snrs="-24, -18, 0"
if [[ "$quick" == "--quick" ]]; then
  vowels=(a)
  consonants=(b g)
  snrs="-24, 0"
fi
echo "== [${SECONDS} s] experiment II: ${#vowels[@]} × ${#consonants[@]} VCV takes tracked with ${kinds[*]}"
tokens=()
for v in "${vowels[@]}"; do for c in "${consonants[@]}"; do tokens+=("$v$c$v"); done; done
printf '%s\n' "${tokens[@]}" | xargs -P "$(nproc 2>/dev/null || echo 2)" -I{} \
  bash "$(dirname "$0")/demo-track-token.sh" "$plavis" "$out/speaker-model" "$exp2/takes" {} "${kinds[@]}"
json_list() { local first=1; for x in "$@"; do printf '%s"%s"' "$([[ $first == 1 ]] || echo ', ')" "$x"; first=0; done; }
cat >"$exp2/design.json" <<DESIGN
{
  "name": "experiment-II",
  "vowels": [$(json_list "${vowels[@]}")],
  "consonants": [$(json_list "${consonants[@]}")],
  "snr_db": [$snrs],
  "conditions": [
    {"name": "ground_truth", "kind": "plf", "trajectories": "takes/{token}/ground_truth.tsv"},
    {"name": "tex_lin", "kind": "plf", "trajectories": "takes/{token}/tex_lin.tsv"},
    {"name": "tex_cst", "kind": "plf", "trajectories": "takes/{token}/tex_cst.tsv"},
    {"name": "la_lin", "kind": "plf", "trajectories": "takes/{token}/la_lin.tsv"}
  ],
  "mcgurk": [],
  "crossfade": false
}
DESIGN
"$plavis" stimuli build "$exp2/design.json" --model "$out/speaker-model" --out "$exp2/stimuli" --quiet

echo "== [${SECONDS} s] plavis serve + simulate (17 SIMULATED participants) + export + analyze log"
exp="$out/experiment"
rm -rf "$exp"
"$plavis" experiment init "$exp" --stimuli "$out/stimuli"
# The log exists before the server starts (its redirection is made by the background child,
# which a loaded machine may schedule after the first read below).
: >"$out/serve.log"
"$plavis" serve "$exp" --port 0 2>"$out/serve.log" &
server_pid=$!
trap 'kill $server_pid 2>/dev/null || true' EXIT
port=""
for _ in $(seq 100); do
  port=$(sed -n 's|.*listening on http://127.0.0.1:\([0-9]*\)/.*|\1|p' "$out/serve.log")
  [[ -n "$port" ]] && break
  sleep 0.1
done
[[ -n "$port" ]] || { cat "$out/serve.log" >&2; exit 1; }
"$plavis" simulate --server "http://127.0.0.1:$port" --participants 17 --concurrency 17 --seed 20050704
kill "$server_pid"; wait "$server_pid" 2>/dev/null || true
trap - EXIT
"$plavis" export "$exp" --out "$exp/responses.tsv"
"$plavis" analyze log "$exp/responses.tsv" --out "$exp/report" --bootstrap "$bootstrap"

write_index "$out"
echo "== [${SECONDS} s] done"
echo
echo "Open $out/index.html: it links every report below, each with a picture."
echo "Open $out/thesis/report.html, $out/simulated/report.html, $out/speaker-model/build-report.html"
echo "and $exp/report/report.html (the served experiment, simulated participants);"
echo "the stimuli are in $out/stimuli (manifest.tsv lists every file with its SNR and A/V offset)."
echo "To run the experiment with people: $plavis serve $exp   (then open the printed URL)"
