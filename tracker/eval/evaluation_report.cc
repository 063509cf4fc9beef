#include "tracker/eval/evaluation_report.h"

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "analysis/plot.h"
#include "analysis/summary.h"
#include "core/atomic_output.h"
#include "core/error.h"
#include "core/text.h"
#include "tracker/eval/time_plot.h"

namespace plavis::tracker {
namespace {

using core::Json;
namespace plot = analysis::plot;

constexpr const char* kLipKeys[4] = {"A", "B", "Pi", "Ps"};
constexpr const char* kLipNames[4] = {"A′ lip width", "B′ lip opening", "Pi lower-lip protrusion",
                                      "Ps upper-lip protrusion"};

std::string Esc(const std::string& s) { return plot::Escape(s); }

std::string Cell(const Json& v, const char* format = "%.2f") {
  return v.is_number() ? core::Format(format, v.get<double>()) : "<span class=\"null\">–</span>";
}

std::vector<double> Doubles(const Json& array) {
  std::vector<double> v;
  for (const auto& x : array) v.push_back(x.is_number() ? x.get<double>() : std::nan(""));
  return v;
}

std::vector<double> Subset(const std::vector<double>& v, const std::vector<int>& frames) {
  std::vector<double> out;
  for (int k : frames) out.push_back(v[static_cast<std::size_t>(k)]);
  return out;
}

std::string SummaryTable(const Json& e) {
  std::string h =
      "<table><thead><tr><th>track</th><th>frames</th><th>RMS median</th><th>RMS p90</th>"
      "<th>RMS max</th><th>|A′|</th><th>|B′|</th><th>|Pi|</th><th>|Ps|</th><th>evals mean</th>"
      "<th>evals median</th></tr></thead><tbody>";
  auto row = [&](const std::string& name, const Json& t, const Json& evals, const Json& frames) {
    h +=
        "<tr><td>" + Esc(name) + "</td><td>" + (frames.is_number() ? frames.dump() : "–") + "</td>";
    for (const char* k : {"median", "p90", "max"}) h += "<td>" + Cell(t["rms_mm"][k]) + "</td>";
    for (const char* k : kLipKeys) {
      h += "<td>" + Cell(t.contains("lip_mm") ? t["lip_mm"][k] : Json(nullptr)) + "</td>";
    }
    h += "<td>" + Cell(evals.is_null() ? evals : evals["mean"], "%.1f") + "</td><td>" +
         Cell(evals.is_null() ? evals : evals["median"], "%.1f") + "</td></tr>";
  };
  for (const auto& [name, t] : e["tracks"].items()) {
    row(name, t, t["evals_per_frame"], t["frames"]);
  }
  row("neutral posture", e["neutral"], nullptr, e["truth"]["frames"]);
  if (!e["modelling"].is_null()) row("modelling error", e["modelling"], nullptr, nullptr);
  return h +
         "</tbody></table>\n<p class=\"caption\">3D RMS error over all model points in the "
         "skull frame (mm); |A′| |B′| |Pi| |Ps|: median absolute errors of the lip "
         "descriptors (mm); evals: cost evaluations per frame. The neutral posture "
         "(α = 0) is the tracker's start; the modelling error is " +
         (e["modelling"].is_null() ? std::string("not available")
                                   : Esc(e["modelling"]["source"].get<std::string>())) +
         ".</p>\n";
}

std::string RmsBoxes(const Json& e, const std::vector<int>* frames, const std::string& title) {
  plot::BoxPlot b;
  b.title = title;
  b.x_label = "";
  b.y_label = "3D RMS error (mm)";
  auto add = [&](const std::string& name, const std::vector<double>& v) {
    b.categories.push_back(name);
    b.values.push_back(frames ? Subset(v, *frames) : v);
  };
  add("neutral", Doubles(e["neutral"]["per_frame"]["rms_mm"]));
  for (const auto& [name, t] : e["tracks"].items()) add(name, Doubles(t["per_frame"]["rms_mm"]));
  if (!e["modelling"].is_null() && frames == nullptr) {
    b.categories.push_back("modelling");
    b.values.push_back(Doubles(e["modelling"]["values"]));
  }
  b.width = std::max(420, 110 * static_cast<int>(b.categories.size()));
  return plot::RenderBoxPlot(b);
}

std::string LipBoxes(const Json& e, const std::vector<int>* frames) {
  std::string h = "<div class=\"figs\">";
  for (int d = 0; d < 4; ++d) {
    plot::BoxPlot b;
    b.title = kLipNames[d];
    b.y_label = "absolute error (mm)";
    const std::vector<double> truth = Doubles(e["truth"]["per_frame"][kLipKeys[d]]);
    for (const auto& [name, t] : e["tracks"].items()) {
      std::vector<double> v = Doubles(t["per_frame"][kLipKeys[d]]);
      for (std::size_t k = 0; k < v.size(); ++k) v[k] = std::abs(v[k] - truth[k]);
      b.categories.push_back(name);
      b.values.push_back(frames ? Subset(v, *frames) : v);
    }
    if (b.categories.empty()) return "";
    b.width = std::max(300, 90 * static_cast<int>(b.categories.size()));
    b.height = 280;
    h += plot::RenderBoxPlot(b);
  }
  return h + "</div>\n";
}

std::string TimePlots(const Json& e) {
  std::string h = "<div class=\"figs\">";
  const std::vector<double> t = Doubles(e["truth"]["per_frame"]["time_s"]);
  for (int d = 0; d < 2; ++d) {
    TimePlot p;
    p.title = kLipNames[d];
    p.y_label = std::string(d == 0 ? "A′" : "B′") + " (mm)";
    p.series.push_back({"truth", t, Doubles(e["truth"]["per_frame"][kLipKeys[d]])});
    for (const auto& [name, track] : e["tracks"].items()) {
      p.series.push_back({name, t, Doubles(track["per_frame"][kLipKeys[d]])});
    }
    if (!e["labels"].is_null()) {
      for (const auto& i : e["labels"]["intervals"]) {
        p.labels.push_back(
            {i["start_s"].get<double>(), i["end_s"].get<double>(), i["text"].get<std::string>()});
      }
    }
    p.width = 900;
    h += RenderTimePlot(p);
  }
  return h + "</div>\n";
}

std::string Trees(const Json& e) {
  std::string h;
  for (const char* kind : {"vowels", "consonants"}) {
    h += std::string("<h3>") + kind + "</h3><div class=\"figs\">";
    for (const auto& [name, tree] : e["trees"][kind].items()) {
      if (tree.is_null()) {
        h += "<p class=\"note\">" + Esc(name) + ": fewer than two " + kind + " sampled.</p>";
        continue;
      }
      plot::DendrogramPlot d;
      d.title = name + " — " + kind;
      d.y_label = "Ward height (mm)";
      d.tree = analysis::DendrogramFromJson(tree);
      d.tree.linkage = analysis::Linkage::kWardD2;
      d.width = std::max(300, 26 * static_cast<int>(d.tree.labels.size()) + 100);
      d.height = 260;
      h += plot::RenderDendrogram(d);
    }
    h += "</div>\n";
  }
  return h;
}

/// The page's style sheet: the reports' common one and this page's own rules.
std::string PageStyle() {
  return analysis::plot::ReportStyle(1250) + R"(.null{color:#999}.note{color:#555;font-size:.9em}
.caption{color:#444;font-size:.9em}.figs{display:flex;flex-wrap:wrap;gap:1em;align-items:flex-start}
dl{display:grid;grid-template-columns:max-content auto;gap:.2em 1em}
)";
}

}  // namespace

std::string RenderEvaluationHtml(const Json& e) {
  const bool labels = !e["labels"].is_null();
  std::string h =
      "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>plavis "
      "tracking evaluation</title><style>" +
      PageStyle() + "</style></head><body>\n<h1>Tracking evaluation</h1>\n";
  h += "<dl><dt>ground truth</dt><dd>" + Esc(e["truth"]["file"].get<std::string>()) + " (" +
       e["truth"]["frames"].dump() + " frames at " + Cell(e["truth"]["fps"], "%.4g") +
       " frames/s)</dd><dt>model</dt><dd>" + Esc(e["model"]["folder"].get<std::string>()) +
       "</dd><dt>labels</dt><dd>" +
       (labels ? Esc(e["labels"]["file"].get<std::string>()) : std::string("none")) +
       "</dd></dl>\n";
  h += "<h2>Summary</h2>\n" + SummaryTable(e);
  h += "<h2>3D error (thesis fig. 4.1, 4.4, 4.7)</h2>\n<div class=\"figs\">" +
       RmsBoxes(e, nullptr, "every frame");
  std::vector<int> centres;
  if (labels) {
    for (const auto& p : e["labels"]["phones"]) centres.push_back(p["frame"].get<int>());
    if (!centres.empty()) h += RmsBoxes(e, &centres, "at the acoustic centres");
  }
  h += "</div>\n<p class=\"caption\">Boxes: quartiles; whiskers: 1.5 IQR; circles: outliers. "
       "<i>neutral</i>: the error of the neutral posture (α = 0) as the solution; "
       "<i>modelling</i>: the model's own error.</p>\n";
  h += "<h2>Lip descriptors (thesis fig. 4.2, 4.5)</h2>\n" + LipBoxes(e, nullptr);
  if (!centres.empty()) h += "<h3>At the acoustic centres</h3>\n" + LipBoxes(e, &centres);
  h += "<h2>Lip width and opening in time (thesis fig. 4.3, 4.10)</h2>\n" + TimePlots(e);
  if (labels && e["trees"].is_object()) {
    h += "<h2>Geometric confusion trees (thesis fig. 4.6)</h2>\n<p class=\"caption\">Postures "
         "(3N-vectors, skull frame) at the acoustic centres; modified Hausdorff distance "
         "between phonemes (eq. 4.1-4.2); Ward's criterion (ward.D2).</p>\n" +
         Trees(e);
  }
  return h + "</body></html>\n";
}

void WriteEvaluationFolder(const std::filesystem::path& dir, const Json& evaluation) {
  core::PrepareOutputParent(dir);
  core::AtomicDirectory out(dir);
  {
    std::ofstream json(out.staging() / "evaluation.json");
    json << evaluation.dump(2) << "\n";
    std::ofstream html(out.staging() / "evaluation.html");
    html << RenderEvaluationHtml(evaluation);
    if (!json || !html) throw core::Error(dir.string() + ": cannot write the evaluation");
  }
  out.Commit();
}

}  // namespace plavis::tracker
