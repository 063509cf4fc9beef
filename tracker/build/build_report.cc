// The model folder and its readable report (thesis 1.6: table 1.1, fig. 1.6-1.8).
#include "tracker/build/build_report.h"

#include <cmath>
#include <filesystem>

#include "analysis/plot.h"
#include "core/atomic_output.h"
#include "core/image.h"
#include "core/text.h"
#include "tracker/build/model_builder.h"
#include "tracker/model/face_mesh.h"
#include "tracker/model/preview.h"

namespace plavis::tracker {
namespace fs = std::filesystem;
namespace plot = analysis::plot;
using core::Json;

namespace {

std::string Cell(const Json& v, int decimals) {
  if (v.is_null()) return "–";
  return core::Format("%.*f", decimals, v.get<double>());
}

std::string Row(const std::string& what, const std::string& value, const std::string& target) {
  return "<tr><td>" + what + "</td><td>" + value + "</td><td>" + target + "</td></tr>";
}

/// The visemes on a factorial plane (fig. 1.7).
std::string Plane(const GuidedPcaResult& pca, const std::vector<std::string>& visemes, int a,
                  int b) {
  plot::ScatterPlot s;
  const auto& names = pca.model.parameter_names();
  s.title = names[a] + " – " + names[b];
  s.x_label = names[a] + " (σ)";
  s.y_label = names[b] + " (σ)";
  s.zero_lines = true;
  for (Eigen::Index v = 0; v < pca.factors.rows(); ++v) {
    s.x.push_back(pca.factors(v, a));
    s.y.push_back(pca.factors(v, b));
    s.labels.push_back(visemes[v]);
  }
  return plot::RenderScatterPlot(s);
}

constexpr const char* kStyle = R"(
body{font-family:"DejaVu Sans",Helvetica,Arial,sans-serif;margin:2em auto;max-width:1200px;color:#111;padding:0 1em}
h1{font-size:1.6em}h2{font-size:1.25em;margin-top:2em;border-bottom:1px solid #ccc;padding-bottom:.2em}
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}th,td{border-bottom:1px solid #ddd;padding:.25em .6em;text-align:right}
th{background:#f4f4f4}td:first-child,th:first-child{text-align:left}.figs{display:flex;flex-wrap:wrap;gap:1em}
.note{color:#555;font-size:.9em}img{border:1px solid #ddd}.banner{background:#fff3cd;border:1px solid #e0c36a;padding:.6em 1em}
)";

/// The page's head and the session it was built from.
std::string HeadHtml(const Json& r, const SessionData& session) {
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>plavis shape "
      "model</title><style>" +
      std::string(kStyle) + "</style></head><body>\n<h1>Speaker shape model: build report</h1>\n";
  if (session.truth) {
    h += "<p class=\"banner\">Built from a <b>simulated</b> recording session (the embedded "
         "virtual speaker); "
         "its ground truth is used only to measure the errors below.</p>";
  }
  h += "<p>Session " + plot::Escape(session.dir.string()) + ": " +
       std::to_string(session.visemes.size()) + " visemes, " +
       std::to_string(session.points.size()) + " points, " +
       std::to_string(session.cameras.size()) + " views; skull frame of <b>" +
       plot::Escape(r["reference_viseme"].get<std::string>()) + "</b>; built in " +
       core::Format("%.2f", r["build_seconds"].get<double>()) + " s.</p>";
  return h;
}

/// The accuracy table: calibration, triangulation, variance, modelling error.
std::string AccuracyHtml(const Json& r) {
  std::string h;
  h += "<h2>Accuracy</h2><table><thead><tr><th>measure</th><th>value</th><th>target</th></tr></"
       "thead><tbody>";
  for (const auto& [camera, rms] : r["calibration_rms_px"].items()) {
    h += Row("calibration RMS reprojection error, " + plot::Escape(camera) + " (px)", Cell(rms, 3),
             "&lt; 0.5");
  }
  if (!r["triangulation_rms_mm"].is_null()) {
    h += Row("triangulation error against the truth, median (mm)",
             Cell(r["triangulation_median_mm"], 3), "&lt; 0.2");
    h += Row("triangulation error, RMS / max (mm)",
             Cell(r["triangulation_rms_mm"], 3) + " / " + Cell(r["triangulation_max_mm"], 3), "");
  }
  h += Row("variance explained by the 7 parameters (%)",
           Cell(r["variance_explained"]["cumulative"], 1), "≥ 93 (thesis: 93-97)");
  h += Row("modelling error per viseme, median (mm)", Cell(r["modelling_error_median_mm"], 3),
           "≤ 0.6 (thesis ≈ 0.5)");
  h += Row("modelling error per viseme, max (mm)", Cell(r["modelling_error_max_mm"], 3), "&lt; 1");
  h += "</tbody></table>";
  return h;
}

/// The variance explained per parameter (table 1.1).
std::string VarianceHtml(const Json& r, const std::vector<std::string>& names) {
  std::string h;
  h += "<h2>Variance explained per parameter (table 1.1)</h2><table><thead><tr>";
  for (const auto& n : names) h += "<th>" + n + "</th>";
  h += "<th>cumulative</th></tr></thead><tbody><tr>";
  for (const auto& n : names) h += "<td>" + Cell(r["variance_explained"][n], 1) + "</td>";
  h += "<td>" + Cell(r["variance_explained"]["cumulative"], 1) + "</td></tr></tbody></table>";
  h += "<p class=\"note\">Thesis, speaker hl: 16.1, 50.1, 10.2, 9.6, 6.7, 1.6, 2.0; cumulative "
       "96.3 %.</p>";
  return h;
}

/// The parameters against the controls they are named after, when measured.
std::string MeaningHtml(const Json& r) {
  std::string h;
  if (r.contains("parameter_control_correlation")) {
    h += "<h2>What the parameters mean</h2><p>Correlation over the visemes of each learned "
         "parameter with the "
         "virtual speaker's own control it is named after (target |r| ≥ "
         "0.9).</p><table><thead><tr><th>parameter</th>"
         "<th>control</th><th>r</th></tr></thead><tbody>";
    for (const auto& [p, c] : r["parameter_control_correlation"].items()) {
      h += "<tr><td>" + p + "</td><td>" + plot::Escape(c["control"].get<std::string>()) +
           "</td><td>" + Cell(c["r"], 3) + "</td></tr>";
    }
    h += "</tbody></table>";
  }
  return h;
}

/// Fig. 1.6: RMS deviation of the data from the mean posture and RMS residual, per viseme.
std::string ModellingErrorHtml(const Json& r) {
  std::string h;
  plot::BoxPlot box;
  box.title = "Deviation per viseme before and after modelling (fig. 1.6)";
  box.y_label = "RMS over the points (mm)";
  box.categories = {"data − mean posture", "residual after 7 parameters"};
  box.values.resize(2);
  for (const auto& [v, d] : r["viseme_deviation_mm"].items())
    box.values[0].push_back(d.get<double>());
  for (const auto& [v, d] : r["viseme_rms_mm"].items()) box.values[1].push_back(d.get<double>());
  plot::BoxPlot residual = box;
  residual.title = "Modelling error per viseme";
  residual.categories = {"residual after 7 parameters"};
  residual.values = {box.values[1]};
  h += "<h2>Modelling error (fig. 1.6)</h2><div class=\"figs\">" + plot::RenderBoxPlot(box) +
       plot::RenderBoxPlot(residual) +
       "</div><table><thead><tr><th>viseme</th><th>RMS residual (mm)</th><th>RMS deviation from "
       "the mean (mm)</th></tr>"
       "</thead><tbody>";
  for (const auto& [v, d] : r["viseme_rms_mm"].items()) {
    h += "<tr><td>" + plot::Escape(v) + "</td><td>" + Cell(d, 3) + "</td><td>" +
         Cell(r["viseme_deviation_mm"][v], 2) + "</td></tr>";
  }
  h += "</tbody></table>";
  return h;
}

/// The visemes on factorial planes (fig. 1.7).
std::string PlanesHtml(const GuidedPcaResult& pca, const std::vector<std::string>& visemes) {
  std::string h;
  h += "<h2>The visemes on factorial planes (fig. 1.7)</h2><div class=\"figs\">" +
       Plane(pca, visemes, 0, 1) + Plane(pca, visemes, 2, 3) + Plane(pca, visemes, 4, 5) +
       Plane(pca, visemes, 6, 0) + "</div>";
  return h;
}

/// The nomograms at ±2σ (fig. 1.8).
std::string NomogramsHtml(const std::vector<std::string>& names) {
  std::string h;
  h += "<h2>Nomograms at ±2σ (fig. 1.8)</h2><p>Blue −2σ, grey 0, red +2σ; front view (as seen "
       "facing the speaker) "
       "and profile.</p><div class=\"figs\">";
  for (const auto& n : names)
    h += "<img src=\"nomograms/" + n + ".png\" alt=\"nomogram of " + n + "\">";
  h += "</div></body></html>\n";
  return h;
}

std::string RenderBuildReport(const BuildResult& result, const SessionData& session) {
  const Json& r = result.report;
  const auto& names = result.pca.model.parameter_names();
  return HeadHtml(r, session) + AccuracyHtml(r) + VarianceHtml(r, names) + MeaningHtml(r) +
         ModellingErrorHtml(r) + PlanesHtml(result.pca, session.visemes) + NomogramsHtml(names);
}

}  // namespace

void WriteModelFolder(const BuildResult& result, const SessionData& session, const fs::path& dir) {
  core::AtomicDirectory out(dir);
  const fs::path& stage = out.staging();
  SaveShapeModel(result.pca.model, stage);
  // The face surface of the point-light renderer (thesis 5.2.3), built once on X0.
  SaveFaceMesh(BuildFaceMesh(result.pca.model), result.pca.model, stage / "mesh.tsv");
  fs::create_directories(stage / "nomograms");
  PreviewOptions fit;
  fit.mm_per_px = 0;  // framed on the model's mean posture
  for (const auto& name : result.pca.model.parameter_names()) {
    core::WritePng(stage / "nomograms" / (name + ".png"),
                   RenderNomogram(result.pca.model, name, 2.0, fit));
  }
  core::WriteFileAtomically(stage / "build-report.json", result.report.dump(2) + "\n");
  core::WriteFileAtomically(stage / "build-report.html", RenderBuildReport(result, session));
  out.Commit();
}

}  // namespace plavis::tracker
