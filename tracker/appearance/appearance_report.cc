// appearance-report.html: the build's measures beside the thesis's (tables 2.1, 2.2) and its
// figures (2.1, 2.3, 2.5-2.7, 2.11), drawn from the report's JSON so that they cannot disagree.
#include <array>

#include "analysis/plot.h"
#include "core/text.h"
#include "tracker/appearance/appearance_builder.h"

namespace plavis::tracker {
namespace plot = analysis::plot;
using core::Json;

namespace {

// The thesis's figures (tables 2.1 and 2.2) per look.
struct ThesisLook {
  std::array<double, 10> eigen;
  std::array<double, 8> rgb, la;  // jaw1 … lar1, cumulative
};
const ThesisLook& Thesis(const std::string& look) {
  static const ThesisLook beads{{38.2, 7.4, 5.3, 4.2, 3.6, 3.1, 3.0, 2.1, 1.9, 1.7},
                                {5.5, 36.0, 5.8, 3.6, 3.7, 1.7, 2.3, 56.8},
                                {6.6, 26.0, 7.8, 4.0, 4.3, 2.1, 2.6, 50.0}};
  static const ThesisLook teleconference{{28.4, 12.0, 5.9, 5.0, 4.3, 3.7, 3.3, 2.9, 2.8, 2.4},
                                         {6.4, 10.8, 9.1, 8.2, 9.5, 8.5, 2.8, 40.2},
                                         {15.5, 8.5, 17.2, 8.2, 14.4, 5.3, 1.6, 49.5}};
  return look == "beads" ? beads : teleconference;
}

std::string Number(const Json& v, int decimals) {
  if (!v.is_number()) return "–";
  return core::Format("%.*f", decimals, v.get<double>());
}

constexpr const char* kStyle = R"(
body{font-family:"DejaVu Sans",Helvetica,Arial,sans-serif;margin:2em auto;max-width:1200px;color:#111;padding:0 1em}
h1{font-size:1.6em}h2{font-size:1.25em;margin-top:2em;border-bottom:1px solid #ccc;padding-bottom:.2em}
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}th,td{border-bottom:1px solid #ddd;padding:.25em .6em;text-align:right}
th{background:#f4f4f4}td:first-child,th:first-child{text-align:left}.figs{display:flex;flex-wrap:wrap;gap:1em;align-items:flex-start}
.note{color:#555;font-size:.9em}img{border:1px solid #ddd;max-width:100%}figure{margin:0}figcaption{font-size:.85em;color:#444;max-width:640px}
)";

std::string Figure(const std::string& file, const std::string& caption) {
  return "<figure><img src=\"figures/" + file + "\" alt=\"" + plot::Escape(caption) +
         "\"><figcaption>" + plot::Escape(caption) + "</figcaption></figure>";
}

/// Table 2.2's row of one kind of data (train, test, thesis).
std::string VarianceRows(const Json& section, const std::vector<std::string>& names,
                         const std::array<double, 8>& thesis, const std::string& what) {
  std::string h;
  for (const char* split : {"train", "test"}) {
    if (!section["variance_explained"].contains(split)) continue;
    const Json& v = section["variance_explained"][split];
    h += "<tr><td>" + what + ", " + split + "</td>";
    for (const auto& n : names) h += "<td>" + Number(v[n], 1) + "</td>";
    h += "<td>" + Number(v["cumulative"], 1) + "</td></tr>";
  }
  h += "<tr class=\"note\"><td>" + what + ", thesis</td>";
  for (const double t : thesis) h += "<td>" + core::Format("%.1f", t) + "</td>";
  return h + "</tr>";
}

std::string TextureSection(const Json& t, const std::vector<std::string>& names,
                           const ThesisLook& thesis) {
  std::string h = "<h2>Texture models (section 2.2)</h2><p>" + Number(t["texels"], 0) +
                  " texels of " + Number(t["texel_mm"], 2) + " mm on a " + Number(t["grid"][0], 0) +
                  " × " + Number(t["grid"][1], 0) + " frontal grid of the neutral posture (" +
                  Number(t["valid_texels"], 0) + " modelled), sampled " +
                  t["sampling"].get<std::string>() +
                  "; one warp of an image into texture space takes " +
                  Number(t["sample_texture_us"], 0) + " µs.</p>";
  h += "<h3>Eigen-visemes (table 2.1)</h3><table><thead><tr><th></th>";
  for (int k = 1; k <= 10; ++k) h += "<th>" + std::to_string(k) + "</th>";
  h += "</tr></thead><tbody><tr><td>this build (%)</td>";
  for (const Json& p : t["eigen_visemes"]["percent"]) h += "<td>" + Number(p, 1) + "</td>";
  h += "</tr><tr><td>cumulative (%)</td>";
  for (const Json& p : t["eigen_visemes"]["cumulative_percent"])
    h += "<td>" + Number(p, 1) + "</td>";
  h += "</tr><tr class=\"note\"><td>thesis (%)</td>";
  for (const double e : thesis.eigen) h += "<td>" + core::Format("%.1f", e) + "</td>";
  h += "</tr></tbody></table>";
  h += "<div class=\"figs\">" +
       Figure("fig2.1-warp.png",
              "Fig. 2.1: a training image and its texture (viseme [a] when "
              "filmed)") +
       Figure("fig2.3-eigenvisemes.png",
              "Fig. 2.3: the first ten eigen-visemes, left to right and top to bottom, "
              "normalised vectorially (grey = 0)") +
       Figure("fig2.7-tex-lin.png",
              "Fig. 2.7: tex_lin: T0, then the modes of jaw1, lips1, "
              "lips2, lips3, lips4, jaw2, lar1 (normalised vectorially)") +
       Figure("fig2.5-texture-variance.png",
              "Fig. 2.5: variance of the training textures per texel (left) and of the residual "
              "after tex_lin (right), same grey scale") +
       Figure("tex-cst.png", "tex_cst: the reference image's texture") +
       Figure("fig2.6-texture-rms.svg",
              "Fig. 2.6: RMS deviation of the textures from their "
              "mean and residual after tex_lin, per viseme") +
       "</div>";
  (void)names;
  return h;
}

std::string LocalSection(const Json& l) {
  std::string h =
      "<h2>Local appearance models (section 2.3)</h2><p>σ0 = " + Number(l["sigma_px"], 4) +
      " px (the camera's " + Number(l["px_per_mm"], 3) +
      " px/mm at the face; the thesis: 5.4174 px for its teleconference framing), " +
      "filters of " + Number(l["filter_size"], 0) +
      " taps (truncation rule: " + l["truncation"].get<std::string>() +
      "); filtering the face's box of " + Number(l["filter_roi_pixels"], 0) + " px takes " +
      Number(l["filter_frame_ms"], 2) + " ms. " + Number(l["selected_count"], 0) +
      " points selected of " + Number(l["candidates"], 0) + " candidates (thesis: 51)";
  const std::size_t rigid = l.contains("rigid_points") ? l["rigid_points"].size() : 0;
  if (rigid > 0) {
    h += ", of which " + std::to_string(rigid) +
         " rigid points added to the thesis's selection (no parameter moves them by more than " +
         Number(l["rigid_max_mm"], 2) + " mm at ±3σ): they pin the head pose";
  }
  h += ".</p>";
  h += "<table><thead><tr><th>parameter</th><th>its 20 best points, best first</th></tr></thead>"
       "<tbody>";
  for (const auto& [p, list] : l["selected_per_parameter"].items()) {
    std::string names;
    for (const Json& n : list) names += (names.empty() ? "" : ", ") + n.get<std::string>();
    h +=
        "<tr><td>" + p + "</td><td style=\"text-align:left\">" + plot::Escape(names) + "</td></tr>";
  }
  h += "</tbody></table><div class=\"figs\">" +
       Figure("fig2.11-selected-points.png",
              "Fig. 2.11: the points of the model seen in the reference image (small dots) and "
              "those selected for the local appearance model (large discs): orange, the "
              "thesis's selection; blue, the rigid points added to it") +
       Figure("local-rms.svg",
              "RMS deviation of the descriptors from their mean and residual "
              "after la_lin, per viseme") +
       "</div>";
  return h;
}

}  // namespace

std::string RenderAppearanceReport(const AppearanceBuild& build) {
  const Json& r = build.report;
  const std::string look = r["look"].get<std::string>();
  const ThesisLook& thesis = Thesis(look);
  std::vector<std::string> names;
  if (build.tex_lin) names = build.tex_lin->parameters;
  if (build.la_lin) names = build.la_lin->parameters;
  if (names.empty()) names = build.tex_cst ? build.tex_cst->parameters : build.la_cst->parameters;
  const Json& training = r["training"];
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>plavis appearance "
      "models: " +
      plot::Escape(look) + "</title><style>" + std::string(kStyle) +
      "</style></head><body>\n<h1>Appearance models: look \"" + plot::Escape(look) + "\"</h1>";
  h += "<p>Session " + plot::Escape(r["session"].get<std::string>()) + ", model " +
       plot::Escape(r["model"].get<std::string>()) + "; built in " +
       Number(r["seconds"]["total"], 1) + " s.</p>";
  h += "<h2>Training material</h2><table><tbody><tr><td>tracking camera, DLT reprojection RMS "
       "(px)</td><td>" +
       Number(r["camera"]["calibration_rms_px"], 3) +
       "</td></tr><tr><td>"
       "visemes (train / test)</td><td>" +
       std::to_string(training["train"].size()) + " / " + std::to_string(training["test"].size()) +
       "</td></tr><tr><td>reference image (tex_cst, "
       "la_cst)</td><td>" +
       plot::Escape(training["reference_viseme"].get<std::string>()) +
       "</td></tr><tr><td>shape model inverted on the triangulated points, RMS median / max "
       "(mm)</td><td>" +
       Number(training["inversion_rms_mm"]["median"], 3) + " / " +
       Number(training["inversion_rms_mm"]["max"], 3) + "</td></tr></tbody></table>";
  std::string test;
  for (const Json& v : training["test"]) test += (test.empty() ? "" : ", ") + v.get<std::string>();
  h += "<p class=\"note\">Held out (section 4.2.1): " + plot::Escape(test) + " — " +
       plot::Escape(training["split_rule"].get<std::string>()) + ".</p>";

  h += "<h2>Variance explained per parameter (table 2.2, %)</h2><table><thead><tr><th></th>";
  for (const auto& n : names) h += "<th>" + n + "</th>";
  h += "<th>cumulative</th></tr></thead><tbody>";
  if (r.contains("texture")) h += VarianceRows(r["texture"], names, thesis.rgb, "RGB");
  if (r.contains("local")) h += VarianceRows(r["local"], names, thesis.la, "LA");
  h += "</tbody></table><p class=\"note\">Per parameter: the variance explained by that "
       "parameter alone; cumulative: by the robust multilinear model. The parameters are "
       "correlated, so the cumulative is not the sum.</p>";
  if (r.contains("texture")) h += TextureSection(r["texture"], names, thesis);
  if (r.contains("local")) h += LocalSection(r["local"]);
  h += "<h2>Time</h2><table><tbody>";
  for (const auto& [phase, s] : r["seconds"].items())
    h += "<tr><td>" + phase + " (s)</td><td>" + Number(s, 2) + "</td></tr>";
  return h + "</tbody></table></body></html>\n";
}

}  // namespace plavis::tracker
