#!/usr/bin/env bash
# write_index OUT: the demo's front page, OUT/index.html, linking every report the demo wrote,
# each with a picture (a figure of the report, a frame, a nomogram). Sourced by scripts/demo.sh;
# sections whose output is absent are left out. Written under a temporary name, then renamed.

# figure_of DIR PATTERN: the first DIR/figures/NN.svg whose text matches PATTERN (grep -E), or
# the first figure when none does; nothing when DIR has no figures.
figure_of() {
  local dir="$1" pattern="$2" f
  [[ -d "$dir/figures" ]] || return 0
  f=$(grep -lE "$pattern" "$dir"/figures/*.svg 2>/dev/null | head -n 1)
  [[ -n "$f" ]] || f=$(ls "$dir"/figures/*.svg 2>/dev/null | head -n 1)
  [[ -n "$f" ]] && echo "${f#"$out"/}"
  return 0
}

# section TITLE LINK PICTURE TEXT: one card (the picture may be an image or a video).
section() {
  local title="$1" link="$2" picture="$3" text="$4" media=""
  [[ -e "$out/$link" ]] || return 0
  case "$picture" in
    "") ;;
    *.mp4 | *.webm) media="<video src=\"$picture\" controls muted loop preload=\"metadata\"></video>" ;;
    *) media="<a href=\"$link\"><img src=\"$picture\" alt=\"$title\"></a>" ;;
  esac
  cat <<CARD
<section><h2><a href="$link">$title</a></h2>$media<p>$text</p></section>
CARD
}

write_index() {
  local out="$1" tmp="$1/index.html.tmp-$$"
  {
    cat <<'HEAD'
<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>plavis demo</title>
<style>
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1100px; color: #222; }
section { display: inline-block; vertical-align: top; width: 520px; margin: 0 1em 2em 0; }
img, video { max-width: 520px; max-height: 380px; border: 1px solid #ccc; background: #fff; }
h2 { font-size: 1.1em; } .sim { color: #a40; }
</style></head><body>
<h1>plavis demo</h1>
<p>Everything below was computed on this machine by <code>bash run.sh demo</code>, from the
embedded defaults: the thesis's own confusion matrices (M. Odisio, INP Grenoble, 2005, table
5.3) and the embedded <em>virtual speaker</em>. <span class="sim">Participants whose ids start
with <code>sim-</code> are SIMULATED</span>: their figures describe a model, not people.</p>
HEAD
    section "Thesis table 5.3: measures, features and perceptual trees" thesis/report.html \
      "$(figure_of "$out/thesis" 'plf \(all SNRs\), [0-9]+ classes')" \
      "Identification, error dispersion, transmitted information by feature, Sumby-Pollack and the single-linkage confusion trees of the nil, natural and plf matrices."
    section "A simulated experiment-I log (17 sim- participants)" simulated/report.html \
      "$(figure_of "$out/simulated" 'Identification rate')" \
      "The whole analysis of a response log: rates by condition and SNR, ANOVA with Greenhouse-Geisser, Holm-adjusted comparisons, McGurk, bootstrap intervals."
    section "The speaker's 3D shape model (chapter 1)" speaker-model/build-report.html \
      "speaker-model/nomograms/jaw1.png" \
      "The virtual speaker filmed in four views, calibrated, triangulated and reduced to 7 articulatory parameters by guided factor analysis; the ±2σ nomogram of jaw1."
    section "An utterance and its point-light face" take-aba/plf.mp4 "take-aba/plf.mp4" \
      "[aba] spoken by the virtual speaker (espeak-ng), its ground truth rendered as the point-light face of section 5.2.3."
    section "The stimuli of experiment I" stimuli/manifest.tsv "stimuli/preview.png" \
      "Every stimulus (nil, natural, plf × VCV × SNR, McGurk) with its checked SNR and A/V offset in manifest.tsv; the picture is the middle frame of the cross-fade token, natural | point-light."
    section "Appearance models of the speaker (chapter 2)" \
      speaker-model/appearance/beads/appearance-report.html \
      "speaker-model/appearance/beads/figures/fig2.11-selected-points.png" \
      "Texture (tex_lin, tex_cst) and local-appearance (la_lin, la_cst) models learned from the 68 visemes filmed by the tracking camera; the points selected for la_lin."
    section "[aba] tracked from its video, and the objective evaluation (chapters 3-4)" \
      tracking/aba-evaluation/evaluation.html "tracking/aba-tex_lin.mp4" \
      "The take's natural video tracked by analysis-by-synthesis with each appearance model (Nelder-Mead), evaluated against the ground truth: 3D error, lip descriptors at the acoustic centres. The video is the tex_lin track rendered as a point-light face."
    section "The stimuli of experiment II (point-light faces from the tracks)" \
      experiment2/stimuli/manifest.tsv "experiment2/stimuli/tex_lin/tex_lin_aba_snr+00.mp4" \
      "Every VCV tracked with tex_lin, tex_cst and la_lin and rendered beside its ground truth, in noise (section 5.5)."
    section "The experiment served to simulated participants" experiment/report/report.html \
      "$(figure_of "$out/experiment/report" 'Identification rate')" \
      "plavis serve, 17 sim- participants answering through the HTTP API, the exported log analysed."
    echo "<p>Generated $(date -u '+%Y-%m-%d %H:%M UTC') by plavis $("$plavis" --version 2>/dev/null | head -n 1).</p>"
    echo "</body></html>"
  } >"$tmp"
  mv "$tmp" "$out/index.html"
}
