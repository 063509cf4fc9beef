#!/usr/bin/env bash
# Tracks the sentences of a `plavis tracking study` folder again with other options and pools
# the frames as the study does (docs/TRACKING.md, "Rigid points, the pose prior and the image's
# reading"): each take's natural.mp4 tracked by `plavis track` with its calibration and t0,
# evaluated by `plavis evaluate` against its ground truth, then per look and kind the median,
# p90 and maximum 3D RMS over every frame of every sentence, the frames above 3 mm, the median
# pose error and the median absolute lip errors over the pooled frames.
#
#   scripts/retrack-study.sh PLAVIS STUDY OUT KINDS [MODEL] [-- plavis track options]
#
# MODEL defaults to STUDY/model (another model folder: e.g. one built with --rigid-points 0).
set -euo pipefail
P="$(realpath "$1")" study="$(realpath "$2")" out="$3" kinds="$4"
shift 4
model="$study/model"
if [[ $# -gt 0 && "$1" != "--" ]]; then model="$(realpath "$1")"; shift; fi
[[ $# -gt 0 && "$1" == "--" ]] && shift
mkdir -p "$out"
for look_dir in "$study"/sentences/*/; do
  look=$(basename "$look_dir")
  for take in "$look_dir"*/; do
    n=$(basename "$take")
    o="$out/$look/$n"
    mkdir -p "$o"
    t0=$(sed -n 's/.*"t0_s": *\([-0-9.e]*\).*/\1/p' "$take/take.json")
    args=()
    for k in ${kinds//,/ }; do
      "$P" track "$take/natural.mp4" --model "$model" --appearance "$k" --look "$look" \
        --calibration "$take/calibration" --start-time "$t0" --quiet --out "$o/$k.tsv" "$@" \
        2>/dev/null
      args+=(--track "$k=$o/$k.tsv")
    done
    "$P" evaluate --truth "$take/ground_truth.tsv" --model "$model" "${args[@]}" \
      --labels "$take/speech.TextGrid" --out "$o/eval" >/dev/null
    echo "retrack: $look $n" >&2
  done
done
python3 - "$out" "$kinds" <<'PY'
import glob, json, statistics, sys
out, kinds = sys.argv[1], sys.argv[2].split(",")
def p90(x):  # R's type 7
    x = sorted(x); h = 0.9 * (len(x) - 1); i = int(h)
    return x[i] + (h - i) * (x[min(i + 1, len(x) - 1)] - x[i])
print("look\tkind\tsentences\tmedian_mm\tp90_mm\tmax_mm\tframes_above_3mm\tpose_mm"
      "\tA_mm\tB_mm\tPi_mm\tPs_mm")
evals = sorted(glob.glob(f"{out}/*/*/eval/evaluation.json"))
for look in sorted({f.split("/")[-4] for f in evals}):
    docs = [json.load(open(f)) for f in evals if f.split("/")[-4] == look]
    for k in kinds:
        tracks = [d["tracks"][k] for d in docs]
        rms = [r for t in tracks for r in t["per_frame"]["rms_mm"]]
        # pose: the median over the sentences of each one's median translation error;
        # lips: the median over the sentences of each one's median absolute error.
        pose = statistics.median(t["pose"]["translation_mm"]["median"] for t in tracks)
        lips = [statistics.median(t["lip_mm"][c] for t in tracks) for c in ("A", "B", "Pi", "Ps")]
        print(f"{look}\t{k}\t{len(tracks)}\t{statistics.median(rms):.3f}\t{p90(rms):.3f}\t"
              f"{max(rms):.2f}\t{sum(r > 3 for r in rms)}\t{pose:.2f}\t" +
              "\t".join(f"{v:.2f}" for v in lips))
PY
