#!/usr/bin/env bash
# The [aba] figures of docs/TRACKING.md: the default session and model, both looks, the four
# appearance models, tracked and evaluated. Usage: scripts/measure-tracking.sh PLAVIS WORK_DIR
set -euo pipefail
P="$(realpath "${1:-build/cli/plavis}")"
work="${2:-/tmp/plavis-tracking}"
mkdir -p "$work"
cd "$work"
[[ -d session ]] || "$P" speaker synth --out session --quiet
[[ -d model ]] || "$P" model build session --out model
for look in beads teleconference; do
  [[ -d model/appearance/$look ]] || "$P" appearance build session --model model --look $look --quiet
  take=aba-$look
  "$P" speaker record aba --model model --look $look --out $take 2>/dev/null
  t0=$(sed -n 's/.*"t0_s": *\([-0-9.e]*\).*/\1/p' $take/take.json)
  args=()
  for k in tex_lin tex_cst la_lin la_cst; do
    "$P" track $take/natural.mp4 --model model --look $look --appearance $k \
      --calibration $take/calibration --start-time "$t0" --quiet --json --out $take/$k.tsv >$take/$k.json
    args+=(--track $k=$take/$k.tsv)
  done
  "$P" evaluate --truth $take/ground_truth.tsv --model model "${args[@]}" \
    --labels $take/speech.TextGrid --out $take/eval
done
