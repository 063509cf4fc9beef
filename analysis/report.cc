#include "analysis/report.h"

#include <cmath>
#include <filesystem>

#include "analysis/confusion.h"
#include "analysis/plot.h"
#include "analysis/summary.h"
#include "core/atomic_output.h"
#include "core/text.h"

namespace plavis::analysis {

using core::Json;
namespace fs = std::filesystem;

namespace {

std::string Num(const Json& v, int decimals = 3) {
  if (v.is_null()) return "<span class=\"null\">–</span>";
  if (!v.is_number()) return plot::Escape(v.get<std::string>());
  return core::Format("%.*f", decimals, v.get<double>());
}

/// A p-value as a paper prints it: 3 decimals, "< 0.001" below.
std::string PValue(const Json& v) {
  if (v.is_null()) return Num(v);
  const double p = v.get<double>();
  return p < 0.001 ? "&lt; 0.001" : core::Format("%.3f", p);
}

std::string Percent(const Json& v, int decimals = 1) {
  return v.is_null() ? Num(v) : core::Format("%.*f", decimals, 100 * v.get<double>());
}

std::string Interval(const Json& v, double scale, int decimals) {
  if (v.is_null()) return "";
  return core::Format(" <span class=\"ci\">[%.*f, %.*f]</span>", decimals,
                      scale * v[0].get<double>(), decimals, scale * v[1].get<double>());
}

std::optional<double> Opt(const Json& v) {
  return v.is_null() ? std::nullopt : std::optional<double>(v.get<double>());
}

ConfusionMatrix MatrixFromJson(const Json& j) {
  ConfusionMatrix m = ConfusionMatrix::Zero(j.at("stimuli").get<std::vector<std::string>>(),
                                            j.at("responses").get<std::vector<std::string>>());
  for (Eigen::Index i = 0; i < m.counts.rows(); ++i) {
    for (Eigen::Index k = 0; k < m.counts.cols(); ++k)
      m.counts(i, k) = j["counts"][i][k].get<double>();
  }
  return m;
}

std::string MeasuresTable(const Json& conditions) {
  std::string h =
      "<table><thead><tr><th>condition</th><th>N</th><th>identification (%) [95 % CI]</th>"
      "<th>ε</th><th>H(s)</th><th>H(r)</th><th>H(M)</th><th>H<sub>ε</sub></th>"
      "<th>d<sub>s</sub></th><th>I (bits)</th><th>T [95 % CI]</th><th>T<sub>MM</sub></th>";
  std::vector<std::string> features;
  if (!conditions.empty()) {
    for (const auto& [f, v] : conditions[0]["measures"]["feature_T"].items()) features.push_back(f);
  }
  for (const auto& f : features) h += "<th>T<sub>" + plot::Escape(f) + "</sub></th>";
  h += "</tr></thead><tbody>\n";
  for (const auto& c : conditions) {
    const Json& m = c["measures"];
    h += "<tr><td>" + plot::Escape(c["condition"].get<std::string>()) + "</td><td>" +
         Num(m["n"], 0) + "</td><td>" + Percent(m["identification_rate"]) +
         Interval(m["ci95_identification_rate"], 100, 1) + "</td><td>" + Num(m["error_rate"]) +
         "</td><td>" + Num(m["H_s"]) + "</td><td>" + Num(m["H_r"]) + "</td><td>" + Num(m["H_M"]) +
         "</td><td>" + Num(m["H_error"]) + "</td><td>" + Num(m["error_dispersion"], 2) +
         "</td><td>" + Num(m["I"]) + "</td><td>" + Num(m["T"]) + Interval(m["ci95_T"], 1, 3) +
         "</td><td>" + Num(m["T_miller_madow"]) + "</td>";
    for (const auto& f : features) h += "<td>" + Num(m["feature_T"][f]) + "</td>";
    h += "</tr>\n";
  }
  h += "</tbody></table>\n";
  std::string notes;
  for (const auto& c : conditions) {
    for (const auto& [k, why] : c["measures"]["null_reasons"].items()) {
      notes += "<li>" + plot::Escape(c["condition"].get<std::string>()) + ", " + k + ": " +
               plot::Escape(why.get<std::string>()) + "</li>";
    }
    if (c["measures"].contains("feature_T_null_reasons")) {
      for (const auto& [k, why] : c["measures"]["feature_T_null_reasons"].items()) {
        notes += "<li>" + plot::Escape(c["condition"].get<std::string>()) + ", T of " + k + ": " +
                 plot::Escape(why.get<std::string>()) + "</li>";
      }
    }
  }
  if (!notes.empty())
    h += "<p class=\"note\">Undefined values (–):</p><ul class=\"note\">" + notes + "</ul>";
  return h;
}

plot::LinePlot Plot(const std::string& title, const std::string& y_label) {
  plot::LinePlot p;
  p.title = title;
  p.x_label = "SNR (dB)";
  p.y_label = y_label;
  return p;
}

std::string CurvesSection(const Json& summary) {
  if (!summary.contains("by_condition_snr")) return "";
  const Json& rows = summary["by_condition_snr"];
  std::vector<std::string> conditions =
      summary["input"]["conditions"].get<std::vector<std::string>>();
  plot::LinePlot rate = Plot("Identification rate (fig. 5.3, left)", "identification rate (%)");
  plot::LinePlot dispersion =
      Plot("Error dispersion (fig. 5.3, right)", "error categories per stimulus");
  rate.y_min = 0;
  rate.y_max = 100;
  dispersion.y_min = 0;
  std::vector<double> snrs;
  std::string table = "<table><thead><tr><th></th><th>condition</th>";
  for (const auto& c : conditions) {
    plot::Series r, d;
    r.name = d.name = c;
    for (const auto& row : rows) {
      if (row["condition"] != c) continue;
      const Json& m = row["measures"];
      r.x.push_back(row["snr_db"].get<double>());
      d.x.push_back(row["snr_db"].get<double>());
      const auto rate_value = Opt(m["identification_rate"]);
      r.y.push_back(rate_value ? std::optional<double>(100 * *rate_value) : std::nullopt);
      const Json& ci = m["ci95_identification_rate"];
      r.low.push_back(ci.is_null() ? std::nullopt
                                   : std::optional<double>(100 * ci[0].get<double>()));
      r.high.push_back(ci.is_null() ? std::nullopt
                                    : std::optional<double>(100 * ci[1].get<double>()));
      d.y.push_back(Opt(m["error_dispersion"]));
    }
    if (snrs.empty()) snrs = r.x;
    rate.series.push_back(r);
    dispersion.series.push_back(d);
  }
  for (const double s : snrs) table += "<th>" + core::Format("%+g", s) + " dB</th>";
  table += "</tr></thead><tbody>";
  for (const char* what : {"identification_rate", "error_dispersion"}) {
    bool first = true;
    for (const auto& c : conditions) {
      table += "<tr><td>";
      if (first)
        table +=
            std::string(what) == "identification_rate" ? "Identification (%)" : "Error dispersion";
      first = false;
      table += "</td><td>" + plot::Escape(c) + "</td>";
      for (const auto& row : rows) {
        if (row["condition"] != c) continue;
        const Json& v = row["measures"][what];
        table += "<td>" + (std::string(what) == "identification_rate" ? Percent(v, 0) : Num(v, 2)) +
                 "</td>";
      }
      table += "</tr>";
    }
  }
  table += "</tbody></table>";
  return "<h2>Identification and error dispersion by SNR</h2>\n<div class=\"figs\">" +
         plot::RenderLinePlot(rate) + plot::RenderLinePlot(dispersion) +
         "</div>\n<p class=\"caption\">Bars: 95 % percentile bootstrap intervals (stimulus rows "
         "resampled). Table 5.2 analogue:</p>" +
         table;
}

std::string HeatmapsSection(const Json& conditions) {
  std::string h = "<h2>Confusion matrices (pooled; table 5.3)</h2>\n<div class=\"figs\">";
  for (const auto& c : conditions) {
    const ConfusionMatrix m = MatrixFromJson(c["confusion"]);
    plot::Heatmap map;
    map.title = c["condition"].get<std::string>();
    map.row_axis = "stimulus";
    map.column_axis = "response";
    map.row_labels = m.stimuli;
    map.column_labels = m.responses;
    map.values = m.counts;
    h += plot::RenderHeatmap(map);
  }
  return h + "</div>\n";
}

std::string TreeFigure(const std::string& title, const Json& tree) {
  if (tree.is_null() || tree.contains("reason")) {
    return "<p class=\"note\">" + plot::Escape(title) + ": no tree (" +
           plot::Escape(tree.value("reason", std::string("no data"))) + ")</p>";
  }
  plot::DendrogramPlot d;
  d.title = title;
  d.y_label = "dissimilarity D = 1 − S / max S";
  d.tree = DendrogramFromJson(tree);
  d.cut_height = tree["cut_height"].get<double>();
  return plot::RenderDendrogram(d);
}

std::string TreesSection(const Json& summary) {
  std::string h = "<h2>Perceptual confusion trees (5.4.2.5)</h2>\n";
  const Json& conditions = summary["conditions"];
  if (!conditions.empty() && conditions[0]["tree"].contains("method")) {
    h += "<p>Linkage: " + conditions[0]["tree"]["method"].get<std::string>() +
         "; dashed line: cut at D = " + Num(conditions[0]["tree"]["cut_height"], 2) + ".</p>";
  }
  h += "<div class=\"figs\">";
  for (const auto& c : conditions) {
    std::string title = c["condition"].get<std::string>() + " (all SNRs)";
    if (c["tree"].contains("class_count")) {
      title += ", " + std::to_string(c["tree"]["class_count"].get<int>()) + " classes";
    }
    h += TreeFigure(title, c["tree"]);
  }
  h += "</div>\n";
  if (summary.contains("by_condition_snr")) {
    h +=
        "<details><summary>Trees at each SNR (fig. 5.5 shows −18 dB)</summary><div class=\"figs\">";
    for (const auto& row : summary["by_condition_snr"]) {
      std::string title = row["condition"].get<std::string>() +
                          core::Format(" at %+g dB", row["snr_db"].get<double>());
      if (row["tree"].contains("class_count")) {
        title += ", " + std::to_string(row["tree"]["class_count"].get<int>()) + " classes";
      }
      h += TreeFigure(title, row["tree"]);
    }
    h += "</div></details>\n";
  }
  return h;
}

std::string SumbyPollackSection(const Json& summary) {
  const Json& sp = summary["sumby_pollack"];
  std::string h = "<h2>Visual contribution (Sumby &amp; Pollack, eq. 5.9)</h2>\n";
  h += "<p>R<sub>vc</sub> = (T<sub>AV</sub> − T<sub>A</sub>) / (1 − T<sub>A</sub>), from relative "
       "transmitted information, against the audio-only condition <b>" +
       plot::Escape(sp["audio_only"].get<std::string>()) + "</b>.</p>";
  if (sp.contains("reason"))
    return h + "<p class=\"note\">" + plot::Escape(sp["reason"].get<std::string>()) + "</p>";
  h += "<table><thead><tr><th>condition</th><th>T<sub>AV</sub></th><th>T<sub>A</sub></"
       "th><th>R<sub>vc</sub> (%)</th></tr></thead><tbody>";
  for (const auto& r : sp["pooled"]) {
    h += "<tr><td>" + plot::Escape(r["condition"].get<std::string>()) + "</td><td>" +
         Num(r["T_AV"]) + "</td><td>" + Num(r["T_A"]) + "</td><td>" + Percent(r["R_vc"]) +
         "</td></tr>";
  }
  h += "</tbody></table>\n<div class=\"figs\">";
  std::vector<std::string> av;
  for (const auto& r : sp["pooled"]) av.push_back(r["condition"].get<std::string>());
  if (sp.contains("by_snr")) {
    plot::LinePlot p = Plot("R_vc by SNR", "relative visual contribution R_vc (%)");
    for (const auto& c : av) {
      plot::Series s;
      s.name = c;
      for (const auto& r : sp["by_snr"]) {
        if (r["condition"] != c) continue;
        s.x.push_back(*core::ParseDouble(r["snr_db"].get<std::string>()));
        const auto v = Opt(r["R_vc"]);
        s.y.push_back(v ? std::optional<double>(100 * *v) : std::nullopt);
      }
      p.series.push_back(s);
    }
    h += plot::RenderLinePlot(p);
  }
  if (sp.contains("by_participant") && !sp["by_participant"].empty()) {
    plot::DotPlot d;
    d.title = "R_vc per participant (fig. 5.4)";
    d.x_label = "participant";
    d.y_label = "R_vc (%)";
    d.series_names = av;
    d.values.assign(av.size(), {});
    d.reference = 0;
    for (const auto& r : sp["by_participant"]) {
      const std::string participant = r["participant"].get<std::string>();
      auto it = std::find(d.categories.begin(), d.categories.end(), participant);
      std::size_t index = it - d.categories.begin();
      if (it == d.categories.end()) {
        d.categories.push_back(participant);
        for (auto& v : d.values) v.push_back(std::nullopt);
      }
      const auto s =
          std::find(av.begin(), av.end(), r["condition"].get<std::string>()) - av.begin();
      const auto v = Opt(r["R_vc"]);
      d.values[s][index] = v ? std::optional<double>(100 * *v) : std::nullopt;
    }
    h += plot::RenderDotPlot(d);
  }
  return h + "</div>\n";
}

std::string AnovaSection(const Json& summary) {
  if (!summary.contains("anova")) return "";
  const Json& a = summary["anova"];
  std::string h = "<h2>Repeated-measures ANOVA</h2>\n<p>Dependent variable: " +
                  plot::Escape(a["dependent"].get<std::string>()) + ".</p>";
  if (a.contains("reason"))
    return h + "<p class=\"note\">Not computed: " + plot::Escape(a["reason"].get<std::string>()) +
           "</p>";
  h += "<table><thead><tr><th>effect</th><th>F(df, df<sub>error</sub>)</th><th>p</th><th>partial "
       "η²</th>"
       "<th>GG ε</th><th>p (GG)</th></tr></thead><tbody>";
  for (const auto& e : a["effects"]) {
    h += "<tr><td>" + plot::Escape(e["effect"].get<std::string>()) + "</td><td>" +
         core::Format("F(%g, %g) = ", e["df_effect"].get<double>(), e["df_error"].get<double>()) +
         Num(e["F"], 2) + "</td><td>" + PValue(e["p"]) + "</td><td>" + Num(e["partial_eta2"], 3) +
         "</td><td>" + Num(e["gg_epsilon"], 3) + "</td><td>" + PValue(e["p_gg"]) + "</td></tr>";
  }
  h += "</tbody></table>\n<h3>Paired t-tests between conditions at each SNR (Holm-adjusted per "
       "SNR)</h3>"
       "<table><thead><tr><th>SNR (dB)</th><th>comparison</th><th>mean difference (points)</th>"
       "<th>t</th><th>df</th><th>p</th><th>p (Holm)</th></tr></thead><tbody>";
  for (const auto& t : a["pairwise"]) {
    h += "<tr><td>" + plot::Escape(t["snr_db"].get<std::string>()) + "</td><td>" +
         plot::Escape(t["a"].get<std::string>()) + " − " + plot::Escape(t["b"].get<std::string>()) +
         "</td><td>" + Num(t.value("mean_difference", Json()), 1) + "</td><td>" +
         Num(t.value("t", Json()), 2) + "</td><td>" + Num(t.value("df", Json()), 0) + "</td><td>" +
         Num(t["p"], 4) + "</td><td>" + Num(t["p_holm"], 4) + "</td></tr>";
  }
  return h + "</tbody></table>\n";
}

std::string McGurkSection(const Json& summary) {
  if (!summary.contains("mcgurk")) return "";
  const Json& rows = summary["mcgurk"];
  std::string h = "<h2>McGurk stimuli (tables 5.5-5.6)</h2>\n";
  if (rows.empty())
    return h + "<p class=\"note\">No incongruent (audio ≠ video) trials in this log.</p>";
  std::vector<std::string> snrs;
  for (const auto& r : rows) {
    const std::string s = r["snr_db"].get<std::string>();
    if (std::find(snrs.begin(), snrs.end(), s) == snrs.end()) snrs.push_back(s);
  }
  std::sort(snrs.begin(), snrs.end(), [](const std::string& a, const std::string& b) {
    return core::ParseDouble(a).value_or(0) < core::ParseDouble(b).value_or(0);
  });
  h += "<p>% of answers equal to the audio consonant (n per cell in the tooltip).</p>"
       "<table><thead><tr><th>condition</th><th>audio–video</th>";
  for (const auto& s : snrs) h += "<th>" + plot::Escape(s) + " dB</th>";
  h += "</tr></thead><tbody>";
  const std::string audio_only = summary["options"].value("audio_only", std::string());
  // Row groups of table 5.5: incongruent audiovisual, the McGurk audio alone (the audio-only
  // condition), congruent references.
  enum Kind { kIncongruent, kAudioOnly, kCongruent };
  const auto kind_of = [&](const Json& r) {
    if (!r["incongruent"].get<bool>()) return kCongruent;
    return r["condition"] == audio_only ? kAudioOnly : kIncongruent;
  };
  const auto key_of = [](const Json& r) {
    const std::string v = r["vowel"].get<std::string>();
    return r["condition"].get<std::string>() + "\t" + v + r["audio"].get<std::string>() + v + "–" +
           v + r["video"].get<std::string>() + v;
  };
  const char* titles[] = {"A–V incongruent", "the McGurk audio alone (audio-only condition)",
                          "references: congruent tokens of the same vowel and consonants"};
  for (const Kind kind : {kIncongruent, kAudioOnly, kCongruent}) {
    std::vector<std::string> keys;
    for (const auto& r : rows) {
      if (kind_of(r) == kind && std::find(keys.begin(), keys.end(), key_of(r)) == keys.end()) {
        keys.push_back(key_of(r));
      }
    }
    if (keys.empty()) continue;
    h += "<tr class=\"group\"><td colspan=\"" + std::to_string(2 + snrs.size()) + "\">" +
         titles[kind] + "</td></tr>";
    for (const auto& key : keys) {
      const auto tab = key.find('\t');
      h += "<tr><td>" + plot::Escape(key.substr(0, tab)) + "</td><td>" +
           plot::Escape(key.substr(tab + 1)) + "</td>";
      for (const auto& s : snrs) {
        std::string cell = "<td></td>";
        for (const auto& r : rows) {
          if (key_of(r) != key || r["snr_db"] != s || kind_of(r) != kind) continue;
          std::string answers;
          for (const auto& [label, n] : r["responses"].items())
            answers += label + ":" + core::Format("%g ", n.get<double>());
          cell = "<td title=\"n = " + core::Format("%g", r["n"].get<double>()) + "; " +
                 plot::Escape(answers) + "\">" + Num(r["audio_answers_percent"], 0) + "</td>";
        }
        h += cell;
      }
      h += "</tr>";
    }
  }
  return h + "</tbody></table>\n";
}

constexpr const char* kStyle = R"(
body{font-family:"DejaVu Sans",Helvetica,Arial,sans-serif;margin:2em auto;max-width:1200px;color:#111;padding:0 1em}
h1{font-size:1.6em;margin-bottom:.2em}h2{font-size:1.25em;margin-top:2em;border-bottom:1px solid #ccc;padding-bottom:.2em}
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}th,td{border-bottom:1px solid #ddd;padding:.25em .6em;text-align:right}
th{background:#f4f4f4}td:first-child,th:first-child{text-align:left}.ci{color:#666;font-size:.85em}
.null{color:#999}.note{color:#555;font-size:.9em}.caption{color:#444;font-size:.9em}
.figs{display:flex;flex-wrap:wrap;gap:1em;align-items:flex-start}.banner{background:#fff3cd;border:1px solid #e0c36a;padding:.6em 1em}
tr.group td{background:#fafafa;font-style:italic;text-align:left}dl{display:grid;grid-template-columns:max-content auto;gap:.2em 1em}
)";

}  // namespace

std::string RenderReport(const Json& summary) {
  const bool log = summary["kind"] == "response_log";
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      "<title>plavis analysis report</title><style>" +
      std::string(kStyle) + "</style></head><body>\n<h1>plavis analysis report</h1>\n";
  if (summary.value("simulated", false)) {
    h += "<p class=\"banner\"><b>Simulated data.</b> Every participant of this log is a virtual "
         "participant (ids starting with “sim-”): these figures describe a model, not people.</p>";
  }
  h += "<dl>";
  if (summary.contains("source"))
    h += "<dt>source</dt><dd>" + plot::Escape(summary["source"].get<std::string>()) + "</dd>";
  if (log) {
    const Json& in = summary["input"];
    h += "<dt>trials analysed</dt><dd>" + core::Format("%lld", in["trials"].get<long long>()) +
         " (rows " + core::Format("%lld", in["rows"].get<long long>()) + ", practice excluded " +
         core::Format("%lld", in["practice_excluded"].get<long long>()) + ", incongruent " +
         core::Format("%lld", in["incongruent_trials"].get<long long>()) +
         ")</dd><dt>participants</dt><dd>" + std::to_string(in["participants"].get<long long>()) +
         "</dd>";
  }
  for (const auto& [k, v] : summary["options"].items()) {
    h += "<dt>" + plot::Escape(k) + "</dt><dd>" + plot::Escape(v.dump()) + "</dd>";
  }
  h += "</dl>\n<h2>Measures per condition (eq. 5.1-5.8)</h2>\n" +
       MeasuresTable(summary["conditions"]);
  h += "<p class=\"caption\">Entropies and information in bits. ε: error rate; d<sub>s</sub>: van "
       "Son's "
       "error dispersion (error categories per stimulus); T = I/H(s): relative transmitted "
       "information; T<sub>MM</sub>: with the Miller-Madow bias correction; T<sub>feature</sub>: "
       "the matrix collapsed over the feature's classes (Miller &amp; Nicely 1955).</p>";
  h += CurvesSection(summary);
  h += HeatmapsSection(summary["conditions"]);
  h += TreesSection(summary);
  h += SumbyPollackSection(summary);
  h += AnovaSection(summary);
  h += McGurkSection(summary);
  h += "<p class=\"note\">Made by plavis. Every number above is in "
       "summary.json.</p></body></html>\n";
  return h;
}

namespace {
std::string SafeName(std::string name) {
  for (char& c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.' ||
          c == '_'))
      c = '_';
  }
  return name;
}
}  // namespace

std::vector<std::string> TopLevelSvgs(const std::string& html) {
  std::vector<std::string> figures;
  int depth = 0;
  std::size_t start = 0;
  for (std::size_t i = html.find('<'); i != std::string::npos; i = html.find('<', i + 1)) {
    if (html.compare(i, 4, "<svg") == 0 &&
        (i + 4 == html.size() || html[i + 4] == ' ' || html[i + 4] == '>')) {
      if (depth++ == 0) start = i;
    } else if (html.compare(i, 6, "</svg>") == 0 && depth > 0 && --depth == 0) {
      figures.push_back(html.substr(start, i + 6 - start) + "\n");
    }
  }
  return figures;
}

void WriteReportFolder(const Json& summary, const fs::path& dir, bool thesis_orientation) {
  core::AtomicDirectory out(dir);
  const fs::path& stage = out.staging();
  fs::create_directories(stage / "confusion");
  const Orientation orientation =
      thesis_orientation ? Orientation::kStimuliAsColumns : Orientation::kStimuliAsRows;
  const auto write_tsv = [&](const std::string& name, const Json& confusion) {
    core::WriteFileAtomically(stage / "confusion" / (SafeName(name) + ".tsv"),
                              FormatCountTable(MatrixFromJson(confusion), orientation));
  };
  for (const auto& c : summary["conditions"]) {
    write_tsv(c["condition"].get<std::string>() + (summary.contains("groups") ? "_pooled" : ""),
              c["confusion"]);
  }
  if (summary.contains("groups")) {
    for (const auto& g : summary["groups"]) {
      std::string name;
      for (const auto& [k, v] : g["by"].items())
        name += (name.empty() ? "" : "_") + v.get<std::string>();
      write_tsv(name.empty() ? "all" : name, g["confusion"]);
    }
  }
  core::WriteFileAtomically(stage / "summary.json", summary.dump(2) + "\n");
  const std::string html = RenderReport(summary);
  core::WriteFileAtomically(stage / "report.html", html);
  // The report's figures as standalone SVG files too (figures/01.svg, … in the page's order),
  // for slides and for pages that link the report (the demo's index).
  const std::vector<std::string> figures = TopLevelSvgs(html);
  if (!figures.empty()) fs::create_directories(stage / "figures");
  for (std::size_t k = 0; k < figures.size(); ++k) {
    core::WriteFileAtomically(stage / "figures" / core::Format("%02zu.svg", k + 1), figures[k]);
  }
  out.Commit();
}

}  // namespace plavis::analysis
