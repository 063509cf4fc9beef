#include "corpora/study/study_report.h"

#include <cmath>
#include <string>

#include "analysis/plot.h"
#include "core/atomic_output.h"
#include "core/text.h"

namespace plavis::study {
using Json = core::Json;
namespace fs = std::filesystem;

namespace {

/// The page's style sheet: the reports' common one and this page's own rules.
std::string PageStyle() {
  return analysis::plot::ReportStyle(1250) + R"(td.text,th.text{text-align:left}.null{color:#999}
.caption{color:#444;font-size:.9em}.figs{display:flex;flex-wrap:wrap;gap:1em;align-items:flex-start}
.as{background:#e7f4e4}.better{background:#d5ecf7}.worse,.not{background:#fbe3d6}.none{color:#888}
dl{display:grid;grid-template-columns:max-content auto;gap:.2em 1em}
)";
}
const char* kLips[4] = {"A", "B", "Pi", "Ps"};

/// What differs between the virtual speaker's material and the thesis's, whatever the numbers
/// (docs/TRACKING-STUDY.md discusses the measured consequences).
constexpr const char* kMaterialNote =
    "<p class=caption>The material differs from the thesis's where it bears on the ranking: the "
    "beads stay in the virtual speaker's beads-look images (the thesis removed them from the "
    "images "
    "for the evaluation of the tracking, section 2.2.1.2, and its pre-processing kept the local "
    "appearance from using them, fig. 4.9), so the local descriptors see high-contrast landmarks "
    "that move with the flesh while the texture models see bead rings at every misregistration "
    "(APPEARANCE.md); the procedural skin has no wrinkles, naso-labial folds or cast shadows that "
    "vary with the articulation (the texture cues the thesis names, section 2.2.1.2); the "
    "teleconference camera is a clean pinhole (the thesis's had lens defects and saturation); the "
    "held-out sentences are spoken by espeak-ng's timing through the virtual speaker's "
    "coarticulation, not by the speaker the models were built from.</p>\n";

std::string Esc(const std::string& s) { return analysis::plot::Escape(s); }
std::string Str(const Json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }
std::string Cell(const Json& v, const char* format = "%.2f") {
  return v.is_number() ? core::Format(format, v.get<double>()) : "<span class=\"null\">–</span>";
}
std::string Link(const std::string& href, const std::string& text) {
  return "<a href=\"" + Esc(href) + "\">" + Esc(text) + "</a>";
}

std::string VerdictClass(const std::string& v) {
  if (v == "as in the thesis") return "as";
  if (v == "better than the thesis") return "better";
  if (v == "worse than the thesis") return "worse";
  if (v == "not as in the thesis") return "not";
  return "none";
}

std::string Settings(const Json& s) {
  const Json& o = s["settings"];
  std::string h = "<dl>";
  const auto item = [&](const std::string& k, const std::string& v) {
    h += "<dt>" + Esc(k) + "</dt><dd>" + v + "</dd>";
  };
  std::string looks, kinds;
  for (const Json& l : o["looks"]) looks += (looks.empty() ? "" : ", ") + l.get<std::string>();
  for (const Json& k : o["kinds"]) kinds += (kinds.empty() ? "" : ", ") + k.get<std::string>();
  item("looks", Esc(looks));
  item("appearance models", Esc(kinds));
  item("sentences", Esc(o["sentences"].dump() + " of the thesis's 77 (appendix), the first ones"));
  item("threads", o["threads"].dump() + (o["quick"].get<bool>() ? " (--quick)" : ""));
  item("session", Esc(Str(s["material"]["session"])) +
                      (s["material"]["session_built"].get<bool>() ? " (filmed by the study)" : ""));
  item("model", Esc(Str(s["material"]["model"])) +
                    (s["material"]["model_built"].get<bool>() ? " (built by the study)" : ""));
  item("machine", Esc(Str(s["machine"]["cpus"]) + " CPUs, load average " +
                      Str(s["machine"]["load_average_start"]) + " at the start, " +
                      Str(s["machine"]["load_average_end"]) + " at the end"));
  item("wall time", Cell(s["seconds"]["total"], "%.0f s"));
  return h + "</dl>\n";
}

std::string ThesisTable(const Json& c) {
  std::string h =
      "<table><thead><tr><th>fig.</th><th class=text>material</th><th class=text>the thesis</th>"
      "<th class=text>measured</th><th class=text>verdict</th></tr></thead><tbody>";
  for (const Json& r : c["rows"]) {
    const std::string v = r["verdict"].get<std::string>();
    h += "<tr class=\"" + VerdictClass(v) + "\"><td>" + Esc(Str(r["figure"])) +
         "</td><td class=text>" + Esc(Str(r["material"])) + "</td><td class=text>" +
         Esc(Str(r["thesis"])) + "</td><td class=text>" + Esc(Str(r["measured"])) +
         "</td><td class=text>" + Esc(v) + "</td></tr>";
  }
  return h + "</tbody></table>\n";
}

std::string RankingTables(const Json& ranking) {
  std::string h;
  for (const auto& [look, per] : ranking.items()) {
    for (const auto& [material, r] : per.items()) {
      std::string measured;
      for (const Json& k : r["measured"])
        measured += (measured.empty() ? "" : " < ") + k.get<std::string>();
      h += "<h3>" + Esc(look + ", " + material) + ": " +
           (r["reproduced"].get<bool>() ? "reproduced" : "not reproduced") +
           "</h3>\n<p>measured: " + Esc(measured) +
           "</p><table><thead><tr><th>thesis</th><th>medians (mm)</th>"
           "<th>first better on</th><th>reproduced</th><th class=text>why "
           "not</th></tr></thead><tbody>";
      for (const Json& p : r["pairs"]) {
        const bool ok = p["reproduced"].get<bool>();
        h += "<tr class=\"" + std::string(ok ? "as" : "not") + "\"><td>" +
             Esc(Str(p["better"]) + " < " + Str(p["worse"])) + "</td><td>" +
             Cell(p["medians_mm"][0]) + " / " + Cell(p["medians_mm"][1]) + "</td><td>" +
             p["wins"].dump() + " of " + p["of"].dump() + "</td><td>" + (ok ? "yes" : "no") +
             "</td><td class=text>" + Esc(Str(p["why"])) + "</td></tr>";
      }
      h += "</tbody></table>\n";
    }
  }
  return h;
}

std::string TargetsTable(const Json& targets) {
  std::string h =
      "<table><thead><tr><th>target</th><th>look</th><th>measured</th><th>met</th></tr></"
      "thead><tbody>";
  for (const Json& t : targets) {
    const std::string met =
        t["met"].is_null() ? "not studied" : (t["met"].get<bool>() ? "yes" : "no");
    h += "<tr class=\"" +
         std::string(met == "yes"  ? "as"
                     : met == "no" ? "not"
                                   : "none") +
         "\"><td>" + Esc(Str(t["target"])) + "</td><td>" + Esc(Str(t["look"])) + "</td><td>" +
         Cell(t["value"]) + "</td><td>" + met + "</td></tr>";
  }
  return h + "</tbody></table>\n";
}

/// The figures whose file starts with `prefix` and ends with `suffix`, side by side.
std::string Figures(const std::vector<StudyFigure>& figures, const std::string& prefix,
                    const std::string& suffix = "") {
  std::string h = "<div class=\"figs\">";
  for (const StudyFigure& f : figures)
    if (f.file.rfind(prefix, 0) == 0 && f.file.size() >= suffix.size() &&
        f.file.compare(f.file.size() - suffix.size(), suffix.size(), suffix) == 0)
      h += "<figure>" + f.svg + "<figcaption class=caption>" + Link(f.file, f.file) +
           "</figcaption></figure>";
  return h + "</div>\n";
}

std::string VisemeSection(const std::string& look, const Json& v,
                          const std::vector<StudyFigure>& figures) {
  std::string h = "<h2>Held-out visemes, " + Esc(look) +
                  " (thesis 4.2.1, fig. 4.1-4.2; 4.3.1, fig. 4.7)</h2>\n";
  h += "<p>" + std::to_string(v["visemes"].size()) +
       " visemes held out of the appearance models' "
       "training; modelling error (the inversion's residual) " +
       Cell(v["modelling"]["rms_mm"]["median"]) + " mm median, " + Cell(v["modelling_mean_mm"]) +
       " mm mean; neutral posture " + Cell(v["neutral"]["rms_mm"]["median"]) +
       " mm median; camera calibrated to " + Cell(v["camera_rms_px"]) + " px.</p>\n";
  for (const char* protocol : {"known_pose", "estimated_pose"}) {
    const Json& p = v[protocol];
    h += "<h3>" +
         std::string(protocol == std::string("known_pose")
                         ? "pose known (the thesis's protocol): α alone"
                         : "pose estimated: (α, t, r) from the reference image's pose") +
         " — " + Link(Str(p["evaluation"]), "evaluation") + "</h3>\n";
    h += "<table><thead><tr><th>model</th><th>median</th><th>p90</th><th>max</th><th>below "
         "modelling</th>"
         "<th>worst</th><th>A′ RMS</th><th>B′ RMS</th><th>Pi RMS</th><th>Ps "
         "RMS</th><th>evals</th></tr></thead><tbody>";
    for (const auto& [kind, t] : p["tracks"].items()) {
      std::string worst;
      for (const Json& w : t["worst"]) worst += (worst.empty() ? "" : " ") + w.get<std::string>();
      h += "<tr><td>" + Esc(kind) + "</td><td>" + Cell(t["rms_mm"]["median"]) + "</td><td>" +
           Cell(t["rms_mm"]["p90"]) + "</td><td>" + Cell(t["rms_mm"]["max"]) + "</td><td>" +
           Cell(Json(100 * t["below_modelling"].get<double>()), "%.0f %%") + "</td><td>" +
           Esc(worst) + "</td>";
      for (const char* d : kLips) h += "<td>" + Cell(t["lip_rms_mm"][d]) + "</td>";
      h += "<td>" + Cell(t["evals_per_frame"]["mean"], "%.0f") + "</td></tr>";
    }
    h += "</tbody></table>\n";
  }
  return h + Figures(figures, "figures/visemes-" + look + ".svg") +
         Figures(figures, "figures/visemes-estimated-" + look);
}

std::string SentenceSection(const std::string& look, const Json& s,
                            const std::vector<StudyFigure>& figures) {
  std::string h =
      "<h2>Sentences, " + Esc(look) + " (thesis 4.2.2, fig. 4.4-4.5; 4.3.2, fig. 4.10)</h2>\n";
  h += "<p>" + std::to_string(s["sentences"].size()) + " sentences, " + s["frames"].dump() +
       " frames, " + s["centres"]["samples"].dump() + " acoustic centres (" +
       s["centres"]["vowels"].dump() + " vowels, " + s["centres"]["consonants"].dump() +
       " consonants). Neutral posture: " + Cell(s["neutral"]["centres"]["rms_mm"]["median"]) +
       " mm median at the centres; modelling error " + Cell(s["modelling"]["rms_mm"]["median"]) +
       " mm median.</p>\n";
  h += "<table><thead><tr><th>model</th><th>frames: median</th><th>p90</th><th>max</th><th>&gt; 3 "
       "mm</th>"
       "<th>centres: "
       "median</th><th>p90</th><th>max</th><th>|A′|</th><th>|B′|</th><th>|Pi|</th><th>|Ps|</th>"
       "<th>A′ RMS</th><th>B′ RMS</th><th>Pi RMS</th><th>Ps RMS</th><th>evals "
       "mean</th><th>median</th>"
       "<th>p95</th><th>frames/s</th></tr></thead><tbody>";
  for (const auto& [kind, t] : s["tracks"].items()) {
    h += "<tr><td>" + Esc(kind) + "</td>";
    for (const char* k : {"median", "p90", "max"})
      h += "<td>" + Cell(t["frames"]["rms_mm"][k]) + "</td>";
    h += "<td>" + t["frames_above_3mm"].dump() + "</td>";
    for (const char* k : {"median", "p90", "max"})
      h += "<td>" + Cell(t["centres"]["rms_mm"][k]) + "</td>";
    for (const char* d : kLips) h += "<td>" + Cell(t["centres"]["lip_mm"][d]) + "</td>";
    for (const char* d : kLips) h += "<td>" + Cell(t["centres"]["lip_rms_mm"][d]) + "</td>";
    for (const char* k : {"mean", "median", "p95"})
      h += "<td>" + Cell(t["evals_per_frame"][k], "%.0f") + "</td>";
    h += "<td>" + Cell(t["frames_per_second"], "%.1f") + "</td></tr>";
  }
  h += "</tbody></table>\n<p class=caption>3D RMS over all model points (mm), skull frame; |A′| … "
       "median absolute errors of the lip descriptors at the centres, then their RMS (the thesis's "
       "fig. "
       "4.5); evals: cost evaluations per frame; frames/s: every frame over the tracking time, end "
       "to "
       "end, while the other worker threads ran too.</p>\n";
  h += Figures(figures, "figures/sentences-centres-" + look) +
       Figures(figures, "figures/sentences-frames-" + look);
  h += Figures(figures, "figures/lips-", "-" + look + ".svg");
  h += "<h3>Each sentence</h3><table><thead><tr><th>#</th><th "
       "class=text>sentence</th><th>frames</th>";
  for (const auto& [kind, t] : s["tracks"].items()) h += "<th>" + Esc(kind) + "</th>";
  h += "<th>neutral</th><th>evaluation</th></tr></thead><tbody>";
  for (const Json& row : s["sentences"]) {
    h += "<tr><td>" + row["id"].dump() + "</td><td class=text>" + Esc(Str(row["text"])) +
         "</td><td>" + row["frames"].dump() + "</td>";
    for (const auto& [kind, t] : row["tracks"].items())
      h += "<td>" + Cell(t["rms_median_mm"]) + "</td>";
    h += "<td>" + Cell(row["neutral_rms_median_mm"]) + "</td><td>" +
         Link(Str(row["evaluation"]), "page") + " " + Link(Str(row["folder"]), "take") +
         "</td></tr>";
  }
  return h +
         "</tbody></table>\n<p class=caption>Median 3D RMS over each sentence's frames (mm).</p>\n";
}

}  // namespace

std::string RenderStudyHtml(const Json& s, const std::vector<StudyFigure>& figures) {
  std::string h =
      "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>plavis "
      "tracking study</title><style>" +
      PageStyle() +
      "</style></head><body>\n<h1>Tracking study: thesis chapter 4 on the virtual speaker</h1>\n";
  h += Settings(s);
  h += "<h2>Beside the thesis</h2>\n" + ThesisTable(s["thesis"]);
  h += "<h2>The ranking tex_lin &lt; tex_cst &lt; la_lin &lt; la_cst</h2>\n" +
       RankingTables(s["thesis"]["ranking"]);
  h += kMaterialNote;
  h += "<h2>The issue's targets (sentences, every frame)</h2>\n" +
       TargetsTable(s["thesis"]["targets"]);
  for (const auto& [look, v] : s["visemes"].items()) h += VisemeSection(look, v, figures);
  for (const auto& [look, v] : s["sentences"].items()) h += SentenceSection(look, v, figures);
  return h + "</body></html>\n";
}

void WriteStudyReport(const fs::path& dir, const Json& study) {
  const std::vector<StudyFigure> figures = StudyFigures(study);
  fs::create_directories(dir / "figures");
  for (const StudyFigure& f : figures) core::WriteFileAtomically(dir / f.file, f.svg);
  core::WriteFileAtomically(dir / "study.json", study.dump(1) + "\n");
  core::WriteFileAtomically(dir / "study.html", RenderStudyHtml(study, figures));
}

}  // namespace plavis::study
