// The figures of study_report.h.
#include <cmath>
#include <string>
#include <vector>

#include "analysis/plot.h"
#include "corpora/study/study_report.h"

namespace plavis::study {
using Json = core::Json;
namespace plot = analysis::plot;

namespace {

std::vector<double> Doubles(const Json& array) {
  std::vector<double> v;
  for (const Json& x : array) v.push_back(x.is_number() ? x.get<double>() : std::nan(""));
  return v;
}

bool AnyFinite(const std::vector<double>& v) {
  for (double x : v)
    if (std::isfinite(x)) return true;
  return false;
}

/// neutral, each kind, modelling.
StudyFigure RmsBoxes(const std::string& file, const std::string& title, const Json& neutral,
                     const Json& tracks, const Json& modelling) {
  plot::BoxPlot b;
  b.title = title;
  b.y_label = "3D RMS error (mm)";
  const auto add = [&](const std::string& name, const std::vector<double>& v) {
    if (!AnyFinite(v)) return;
    b.categories.push_back(name);
    b.values.push_back(v);
  };
  add("neutral", Doubles(neutral));
  for (const auto& [kind, t] : tracks.items()) add(kind, Doubles(t));
  add("modelling", Doubles(modelling));
  b.width = 120 + 80 * static_cast<int>(b.categories.size());
  return {file, title, plot::RenderBoxPlot(b)};
}

Json Values(const Json& tracks, std::initializer_list<std::string> path) {
  Json out = Json::object();
  for (const auto& [kind, t] : tracks.items()) {
    const Json* at = &t;
    for (const std::string& key : path) at = at != nullptr ? core::FindPath(*at, {key}) : nullptr;
    out[kind] = at != nullptr ? *at : Json(nullptr);
  }
  return out;
}

void VisemeFigures(const std::string& look, const Json& v, std::vector<StudyFigure>& out) {
  out.push_back(RmsBoxes(
      "figures/visemes-" + look + ".svg",
      "Held-out visemes, " + look + ", pose known (fig. " + (look == "beads" ? "4.1" : "4.7") + ")",
      v["neutral"]["values"], Values(v["known_pose"]["tracks"], {"values"}),
      v["modelling"]["values"]));
  out.push_back(RmsBoxes("figures/visemes-estimated-" + look + ".svg",
                         "Held-out visemes, " + look + ", pose estimated", v["neutral"]["values"],
                         Values(v["estimated_pose"]["tracks"], {"values"}),
                         v["modelling"]["values"]));
}

void SentenceFigures(const std::string& look, const Json& s, std::vector<StudyFigure>& out) {
  out.push_back(RmsBoxes(
      "figures/sentences-centres-" + look + ".svg",
      "Sentences at the acoustic centres, " + look + (look == "beads" ? " (fig. 4.4)" : ""),
      s["neutral"]["centres"]["values"], Values(s["tracks"], {"centres", "values"}),
      s["modelling"]["values"]));
  out.push_back(RmsBoxes("figures/sentences-frames-" + look + ".svg",
                         "Sentences, every frame, " + look, s["neutral"]["frames"]["values"],
                         Values(s["tracks"], {"frames", "values"}), s["modelling"]["values"]));
  const char* keys[4] = {"A", "B", "Pi", "Ps"};
  const char* names[4] = {"|A′| lip width", "|B′| lip opening", "|Pi| lower-lip protrusion",
                          "|Ps| upper-lip protrusion"};
  for (int d = 0; d < 4; ++d) {
    plot::BoxPlot b;
    b.title = std::string(names[d]) + ", " + look;
    b.y_label = "absolute error (mm)";
    for (const auto& [kind, t] : s["tracks"].items()) {
      const std::vector<double> v = Doubles(t["centres"]["lip_abs_values"][keys[d]]);
      if (!AnyFinite(v)) continue;
      b.categories.push_back(kind);
      b.values.push_back(v);
    }
    if (b.categories.empty()) continue;
    b.width = 120 + 70 * static_cast<int>(b.categories.size());
    b.height = 280;
    out.push_back({"figures/lips-" + std::string(keys[d]) + "-" + look + ".svg", b.title,
                   plot::RenderBoxPlot(b)});
  }
}

}  // namespace

std::vector<StudyFigure> StudyFigures(const Json& study) {
  std::vector<StudyFigure> out;
  for (const auto& [look, v] : study["visemes"].items()) VisemeFigures(look, v, out);
  for (const auto& [look, s] : study["sentences"].items()) SentenceFigures(look, s, out);
  return out;
}

}  // namespace plavis::study
