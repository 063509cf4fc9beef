#!/usr/bin/env python3
"""Print the tables of a tracking study as GitHub markdown.

Reads the study.json written by `plavis tracking study --out STUDY` and prints
the tables of docs/TRACKING-STUDY.md, "Measured: the full study", each after
its `### ...` heading, ready to paste:

  - Held-out visemes (both protocols, every kind, the neutral and modelling rows)
  - Sentences (pooled over the sentences) and the per-sentence medians
  - Beside the thesis (thesis.rows: the measured and verdict strings as written)
  - The ranking (thesis.ranking)
  - The issue's targets (thesis.targets)

Only the headings and the tables: the prose between them is the writer's.

    python3 scripts/study-tables.py STUDY/study.json > tables.md

The format of study.json is in docs/FORMATS.md. Python 3, standard library only.
Exit status 2 if the file is missing, is not JSON or is not a study.json.
"""

import json
import sys

FORMAT = "plavis-tracking-study-1"
LIPS = ("A", "B", "Pi", "Ps")
PROTOCOLS = (("known_pose", "known pose"), ("estimated_pose", "estimated pose"))


class NotAStudy(Exception):
    """The file cannot be read as a study.json."""


# ---------------------------------------------------------------- formatting


def mm(x):
    """A length in mm: two decimals."""
    return f"{x:.2f}"


def integer(x):
    """A count or mean count, rounded to an integer (half to even, as %.0f)."""
    return f"{x:.0f}"


def share(x):
    """A share of 0..1 as "36 %"."""
    return f"{100 * x:.0f} %"


def stats3(s):
    """median / p90 / max of a statistics object."""
    return " / ".join(mm(s[k]) for k in ("median", "p90", "max"))


def lips(d):
    """The four lip descriptors A′ B′ Pi Ps, space separated."""
    return " ".join(mm(d[k]) for k in LIPS)


def cell(text):
    """A table cell: the pipes of the text escaped."""
    return str(text).replace("|", "\\|")


def row(*cells):
    """A table row. An empty cell comes out as "|  |"."""
    return "| " + " | ".join(cell(c) for c in cells) + " |"


def header(*names):
    return [row(*names), row(*(["---"] * len(names)))]


def count_text(counts, what):
    """"14 visemes per look", or "14 / 12 visemes" when the looks differ."""
    values = sorted(set(counts))
    if len(values) == 1:
        return f"{values[0]} {what} per look"
    return " / ".join(str(c) for c in counts) + f" {what}"


# ---------------------------------------------------------------- tables


def visemes_table(study):
    looks = study["settings"]["looks"]
    kinds = study["settings"]["kinds"]
    visemes = study["visemes"]
    counts = [len(visemes[look]["visemes"]) for look in looks]
    lines = [f"### Held-out visemes (3D RMS over all model points, mm; "
             f"{count_text(counts, 'visemes')})", ""]
    lines += header("look", "protocol", "model", "median", "p90", "max",
                    "below modelling", "worst three", "A′ B′ Pi Ps RMS", "evals")
    for look in looks:
        v = visemes[look]
        for key, protocol in PROTOCOLS:
            for kind in kinds:
                t = v[key]["tracks"][kind]
                s = t["rms_mm"]
                lines.append(row(look, protocol, kind, mm(s["median"]), mm(s["p90"]),
                                 mm(s["max"]), share(t["below_modelling"]),
                                 " ".join(t["worst"]), lips(t["lip_rms_mm"]),
                                 integer(t["evals_per_frame"]["mean"])))
        for name, below in (("neutral", ""),
                            ("modelling", f"(mean {mm(v['modelling_mean_mm'])})")):
            s = v[name]["rms_mm"]
            lines.append(f"| {look} | | {name} | {mm(s['median'])} | {mm(s['p90'])} | "
                         f"{mm(s['max'])} | {below} | | | |")
    return lines


def sentences_table(study):
    looks = study["settings"]["looks"]
    kinds = study["settings"]["kinds"]
    sentences = study["sentences"]
    ids = [s["id"] for s in sentences[looks[0]]["sentences"]]
    span = f"{min(ids)}-{max(ids)}" if len(ids) > 1 else f"{ids[0]}"
    counts = [sentences[look]["frames"] for look in looks]
    lines = [f"### Sentences {span} ({count_text(counts, 'frames')})", ""]
    lines += header("look", "model", "every frame: median / p90 / max", "> 3 mm",
                    "centres: median / p90 / max", "|A′| |B′| |Pi| |Ps| at centres",
                    "RMS at centres", "evals mean / median / p95", "frames/s",
                    "at budget")
    for look in looks:
        s = sentences[look]
        for kind in kinds:
            t = s["tracks"][kind]
            e = t["evals_per_frame"]
            lines.append(row(look, kind, stats3(t["frames"]["rms_mm"]),
                             t["frames_above_3mm"], stats3(t["centres"]["rms_mm"]),
                             lips(t["centres"]["lip_mm"]), lips(t["centres"]["lip_rms_mm"]),
                             " / ".join(integer(e[k]) for k in ("mean", "median", "p95")),
                             f"{t['frames_per_second']:.1f}", t["frames_at_budget"]))
        neutral = s["neutral"]
        lines.append(f"| {look} | neutral | {stats3(neutral['frames']['rms_mm'])} | | "
                     f"{stats3(neutral['centres']['rms_mm'])} | | | | | |")
        # The modelling error is known on every frame only (no centres column).
        lines.append(f"| {look} | modelling | {stats3(s['modelling']['rms_mm'])} | |  "
                     f"| | | | | |")
    return lines


def per_sentence_table(study):
    looks = study["settings"]["looks"]
    kinds = study["settings"]["kinds"]
    lines = ["Per sentence (median over its frames, mm):", ""]
    lines += header("look", "#", "sentence", *kinds, "neutral")
    for look in looks:
        for s in study["sentences"][look]["sentences"]:
            lines.append(row(look, s["id"], s["text"],
                             *(mm(s["tracks"][kind]["rms_median_mm"]) for kind in kinds),
                             mm(s["neutral_rms_median_mm"])))
    return lines


def thesis_table(study):
    lines = ["### Beside the thesis", ""]
    lines += header("fig.", "material", "the thesis", "measured", "verdict")
    for r in study["thesis"]["rows"]:
        lines.append(row(r["figure"], r["material"], r["thesis"], r["measured"],
                         r["verdict"]))
    return lines


def ranking_table(study):
    lines = ["### The ranking", ""]
    lines += header("look", "material", "measured (best first)", "thesis pair",
                    "medians (mm)", "first better on", "reproduced")
    for look, materials in study["thesis"]["ranking"].items():
        for material, r in materials.items():
            first = (look, material, " < ".join(r["measured"]))
            for i, p in enumerate(r["pairs"]):
                if p["reproduced"]:
                    reproduced = "yes"
                else:
                    reproduced = f"no: {p['why']}" if p["why"] else "no"
                lines.append(row(*(first if i == 0 else ("", "", "")),
                                 f"{p['better']} < {p['worse']}",
                                 " / ".join(mm(m) for m in p["medians_mm"]),
                                 f"{p['wins']} of {p['of']}", reproduced))
    return lines


def targets_table(study):
    lines = ["### The issue's targets (sentences, every frame)", ""]
    lines += header("target", "look", "measured", "met")
    for t in study["thesis"]["targets"]:
        lines.append(row(t["target"], t["look"], mm(t["value"]),
                         "yes" if t["met"] else "no"))
    return lines


# ---------------------------------------------------------------- main


def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            study = json.load(f)
    except OSError as e:
        raise NotAStudy(f"cannot read {path}: {e.strerror}") from e
    except (ValueError, UnicodeDecodeError) as e:
        raise NotAStudy(f"{path} is not JSON: {e}") from e
    if not isinstance(study, dict) or study.get("format") != FORMAT:
        found = study.get("format") if isinstance(study, dict) else None
        raise NotAStudy(f"{path} is not a study.json (format {found!r}, "
                        f"expected {FORMAT!r}; written by `plavis tracking study`)")
    return study


def tables(study):
    out = []
    for table in (visemes_table, sentences_table, per_sentence_table, thesis_table,
                  ranking_table, targets_table):
        out += table(study) + [""]
    return "\n".join(out)


def main(argv):
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip(), file=sys.stderr)
        return 0 if len(argv) == 2 else 2
    path = argv[1]
    try:
        text = tables(load(path))
    except NotAStudy as e:
        print(f"study-tables: {e}", file=sys.stderr)
        return 2
    except (KeyError, IndexError, TypeError, ValueError) as e:
        print(f"study-tables: {path} is not a complete study.json "
              f"({type(e).__name__}: {e})", file=sys.stderr)
        return 2
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
