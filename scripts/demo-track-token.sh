#!/usr/bin/env bash
# One VCV of experiment II for the demo: the virtual speaker's take (speech, labels, ground
# truth, natural video, its camera's calibration), tracked from its video with each appearance
# model. Usage: scripts/demo-track-token.sh PLAVIS MODEL TAKES_DIR TOKEN KIND...
set -euo pipefail
plavis="$1" model="$2" takes="$3" token="$4"
shift 4
take="$takes/$token"
"$plavis" speaker record "$token" --model "$model" --out "$take" 2>/dev/null
t0=$(sed -n 's/.*"t0_s": *\([-0-9.e]*\).*/\1/p' "$take/take.json")
for kind in "$@"; do
  "$plavis" track "$take/natural.mp4" --model "$model" --appearance "$kind" \
    --calibration "$take/calibration" --start-time "$t0" --quiet --out "$take/$kind.tsv" \
    2>>"$takes/track.log"
done
echo "  $token: recorded and tracked with $*"
