#include "corpora/study/robustness_report.h"

#include <cmath>
#include <optional>

#include "analysis/plot.h"
#include "core/atomic_output.h"
#include "core/text.h"

namespace plavis::study {
using Json = core::Json;
namespace fs = std::filesystem;
namespace plot = analysis::plot;

namespace {

/// The page's style sheet: the reports' common one and this page's own rules.
std::string PageStyle() {
  return analysis::plot::ReportStyle(1250) + R"(.caption{color:#444;font-size:.9em}
.figs{display:flex;flex-wrap:wrap;gap:1em;align-items:flex-start}
)";
}

/// The x axis of each factor's curves.
std::string AxisLabel(const std::string& factor, const Json& settings) {
  if (factor == "noise_sigma") return "camera noise σ (grey levels)";
  if (factor == "gain") return "illumination gain";
  return core::Format("head motion σ (mm; rotation σ %g °/mm)",
                      settings["head_motion_deg_per_mm"].get<double>());
}

std::string FactorTitle(const std::string& factor) {
  if (factor == "noise_sigma") return "camera noise";
  if (factor == "gain") return "global illumination";
  return "head motion";
}

std::optional<double> Opt(const Json& v) {
  if (v.is_number()) return v.get<double>();
  return std::nullopt;
}

std::string Number(const Json& v) {
  return v.is_number() ? core::Format("%.6g", v.get<double>()) : "nan";
}

std::string Cell(const Json& v, const char* format = "%.2f") {
  return v.is_number() ? core::Format(format, v.get<double>()) : "–";
}

StudyFigure Curves(const std::string& look, const std::string& factor, const Json& f,
                   const Json& settings, const std::string& stat) {
  plot::LinePlot p;
  p.title = FactorTitle(factor) + ", " + look + ": " + (stat == "median" ? "median" : "p90") +
            " 3D RMS error";
  p.x_label = AxisLabel(factor, settings);
  p.y_label = stat + " 3D RMS error (mm)";
  p.y_min = 0;
  std::vector<double> x;
  for (const Json& v : f["levels"]) x.push_back(v.get<double>());
  p.x_ticks = x;
  for (const auto& [kind, c] : f["kinds"].items()) {
    plot::Series s;
    s.name = kind;
    s.x = x;
    for (const Json& v : c[stat + "_mm"]) s.y.push_back(Opt(v));
    p.series.push_back(std::move(s));
  }
  const std::string file = "figures/" + look + "-" + factor + "-" + stat + ".svg";
  return {file, p.title, plot::RenderLinePlot(p)};
}

std::string Table(const std::string& look, const Json& l) {
  std::string h =
      "<table><thead><tr><th>factor</th><th>level</th><th>model</th><th>frames</th><th>median"
      "</th><th>p90</th><th>max</th><th>&gt; 3 mm</th><th>pose error t (mm)</th><th>r (°)</th>"
      "<th>evals</th></tr></thead><tbody>\n";
  for (const auto& [factor, f] : l["factors"].items()) {
    for (const auto& [kind, c] : f["kinds"].items()) {
      for (const Json& p : c["points"]) {
        h += "<tr><td>" + plot::Escape(factor) + "</td><td>" + Cell(p["level"], "%g") +
             "</td><td>" + plot::Escape(kind) + "</td><td>" + Cell(p["frames"], "%.0f") +
             "</td><td>" + Cell(p["rms_mm"]["median"]) + "</td><td>" + Cell(p["rms_mm"]["p90"]) +
             "</td><td>" + Cell(p["rms_mm"]["max"]) + "</td><td>" +
             Cell(p["frames_above_3mm"], "%.0f") + "</td><td>" +
             Cell(p["translation_error_mm"]["median"]) + "</td><td>" +
             Cell(p["rotation_error_deg"]["median"]) + "</td><td>" +
             Cell(p["evals_per_frame"]["mean"], "%.0f") + "</td></tr>\n";
      }
    }
  }
  return h + "</tbody></table>\n<p class=caption>" + plot::Escape(look) +
         ": 3D RMS error over all model points (skull frame, mm) of every frame of the "
         "sentences, pooled; the head-pose error (translation ‖t − t_truth‖, rotation angle) as "
         "medians.</p>\n";
}

std::string Takes(const Json& l) {
  std::string h = "<p class=caption>Takes:";
  for (const Json& t : l["takes"]) {
    const std::string folder = t["folder"].get<std::string>();
    h += core::Format(" <a href=\"%s/\">sentence %d, head motion %g mm</a>",
                      plot::Escape(folder).c_str(), t["sentence"].get<int>(),
                      t["head_motion_mm"].get<double>());
  }
  return h + ".</p>\n";
}

std::string Sentences(int n) {
  return n == 1 ? std::string("Sentence 1") : core::Format("Sentences 1-%d", n);
}

}  // namespace

std::string RobustnessTsv(const Json& r) {
  std::string tsv =
      "look\tfactor\tlevel\tkind\tframes\trms_median_mm\trms_p90_mm\trms_max_mm\t"
      "frames_above_3mm\ttranslation_median_mm\trotation_median_deg\tevals_mean\t"
      "frames_at_budget\n";
  for (const auto& [look, l] : r["looks"].items()) {
    for (const auto& [factor, f] : l["factors"].items()) {
      for (const auto& [kind, c] : f["kinds"].items()) {
        for (const Json& p : c["points"]) {
          tsv += look + "\t" + factor + "\t" + Number(p["level"]) + "\t" + kind + "\t" +
                 Number(p["frames"]) + "\t" + Number(p["rms_mm"]["median"]) + "\t" +
                 Number(p["rms_mm"]["p90"]) + "\t" + Number(p["rms_mm"]["max"]) + "\t" +
                 Number(p["frames_above_3mm"]) + "\t" +
                 Number(p["translation_error_mm"]["median"]) + "\t" +
                 Number(p["rotation_error_deg"]["median"]) + "\t" +
                 Number(p["evals_per_frame"]["mean"]) + "\t" + Number(p["frames_at_budget"]) + "\n";
        }
      }
    }
  }
  return tsv;
}

std::vector<StudyFigure> RobustnessFigures(const Json& r) {
  std::vector<StudyFigure> figures;
  for (const auto& [look, l] : r["looks"].items())
    for (const auto& [factor, f] : l["factors"].items())
      for (const char* stat : {"median", "p90"})
        figures.push_back(Curves(look, factor, f, r["settings"], stat));
  return figures;
}

std::string RenderRobustnessHtml(const Json& r, const std::vector<StudyFigure>& figures) {
  const Json& s = r["settings"];
  std::string h =
      "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>plavis tracking "
      "robustness</title><style>" +
      PageStyle() +
      "</style></head><body>\n<h1>Tracking robustness: camera noise, illumination, head "
      "motion</h1>\n";
  h += core::Format(
      "<p class=caption>%s of the thesis's appendix, recorded by the virtual speaker and "
      "tracked (pose estimated) with each appearance model; camera noise (Gaussian, seed "
      "%s) and gain applied to every decoded frame of the takes with the head at rest (plavis "
      "track --noise-sigma, --gain); head motion in takes recorded with it (σ per translation, "
      "%g ° per mm per rotation angle). Model %s; %.0f s on %d threads (load %s → %s).</p>\n",
      Sentences(s["sentences"].get<int>()).c_str(), s["seed"].dump().c_str(),
      s["head_motion_deg_per_mm"].get<double>(),
      plot::Escape(s["model"].get<std::string>()).c_str(), r["seconds"]["total"].get<double>(),
      s["threads"].get<int>(), r["machine"]["load_average_start"].dump().c_str(),
      r["machine"]["load_average_end"].dump().c_str());
  for (const auto& [look, l] : r["looks"].items()) {
    h += "<h2>" + plot::Escape(look) + "</h2>\n<div class=figs>\n";
    for (const StudyFigure& f : figures)
      if (f.file.rfind("figures/" + look + "-", 0) == 0) h += f.svg + "\n";
    h += "</div>\n" + Table(look, l) + Takes(l);
  }
  return h +
         "<p class=caption>robustness.json, robustness.tsv: the same figures.</p></body></html>\n";
}

void WriteRobustnessReport(const fs::path& dir, const Json& r) {
  const std::vector<StudyFigure> figures = RobustnessFigures(r);
  fs::create_directories(dir / "figures");
  for (const StudyFigure& f : figures) core::WriteFileAtomically(dir / f.file, f.svg);
  core::WriteFileAtomically(dir / "robustness.json", r.dump(1) + "\n");
  core::WriteFileAtomically(dir / "robustness.tsv", RobustnessTsv(r));
  core::WriteFileAtomically(dir / "index.html", RenderRobustnessHtml(r, figures));
}

}  // namespace plavis::study
