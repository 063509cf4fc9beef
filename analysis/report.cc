#include "analysis/report.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "analysis/confusion.h"
#include "analysis/json_text.h"
#include "analysis/plot.h"
#include "analysis/report_html.h"
#include "analysis/summary.h"
#include "core/atomic_output.h"
#include "core/error.h"
#include "core/text.h"

namespace plavis::analysis {

using core::Json;
namespace fs = std::filesystem;

using namespace report_html;  // NOLINT: the page helpers

namespace {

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
         IntervalText(m["ci95_identification_rate"], 100, 1) + "</td><td>" + Num(m["error_rate"]) +
         "</td><td>" + Num(m["H_s"]) + "</td><td>" + Num(m["H_r"]) + "</td><td>" + Num(m["H_M"]) +
         "</td><td>" + Num(m["H_error"]) + "</td><td>" + Num(m["error_dispersion"], 2) +
         "</td><td>" + Num(m["I"]) + "</td><td>" + Num(m["T"]) + IntervalText(m["ci95_T"], 1, 3) +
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
  plot::LinePlot rate =
      Plot("Identification rate (fig. 5.3 / 5.7, left)", "identification rate (%)");
  plot::LinePlot dispersion =
      Plot("Error dispersion (fig. 5.3 / 5.7, right)", "error categories per stimulus");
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
         "</div>\n<p class=\"caption\">Bars: 95 % percentile bootstrap intervals (" +
         (summary["options"].value("bootstrap_unit", std::string()) == "participant"
              ? std::string("participants resampled")
              : std::string("stimulus rows resampled")) +
         "). Table 5.2 analogue:</p>" + table;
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

/// R_vc per participant: one dot per participant (fig. 5.4), or, beyond kMaxDots participants,
/// one box per condition.
std::string ParticipantFigure(const Json& rows, const std::vector<std::string>& av) {
  constexpr std::size_t kMaxDots = 40;
  std::map<std::string, std::size_t> index;  // participant → category
  std::vector<std::string> participants;
  for (const auto& r : rows) {
    const std::string participant = r["participant"].get<std::string>();
    if (index.emplace(participant, participants.size()).second) participants.push_back(participant);
  }
  std::vector<std::vector<std::optional<double>>> values(
      av.size(), std::vector<std::optional<double>>(participants.size()));
  for (const auto& r : rows) {
    const auto s = std::find(av.begin(), av.end(), r["condition"].get<std::string>()) - av.begin();
    const auto v = Opt(r["R_vc"]);
    values[s][index[r["participant"].get<std::string>()]] =
        v ? std::optional<double>(100 * *v) : std::nullopt;
  }
  if (participants.size() > kMaxDots) {
    plot::BoxPlot b;
    b.title = core::Format("R_vc per participant (%zu participants)", participants.size());
    b.x_label = "condition";
    b.y_label = "R_vc (%)";
    b.categories = av;
    for (const auto& series : values) {
      std::vector<double> sample;
      for (const auto& v : series) {
        if (v) sample.push_back(*v);
      }
      b.values.push_back(std::move(sample));
    }
    return plot::RenderBoxPlot(b);
  }
  plot::DotPlot d;
  d.title = "R_vc per participant (fig. 5.4)";
  d.x_label = "participant";
  d.y_label = "R_vc (%)";
  d.series_names = av;
  d.categories = participants;
  d.values = std::move(values);
  d.reference = 0;
  return plot::RenderDotPlot(d);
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
        s.x.push_back(r["snr_db"].get<double>());
        const auto v = Opt(r["R_vc"]);
        s.y.push_back(v ? std::optional<double>(100 * *v) : std::nullopt);
      }
      p.series.push_back(s);
    }
    h += plot::RenderLinePlot(p);
  }
  if (sp.contains("by_participant") && !sp["by_participant"].empty()) {
    h += ParticipantFigure(sp["by_participant"], av);
  }
  return h + "</div>\n";
}

/// The page's style sheet: the reports' common one and this page's own rules.
std::string PageStyle() {
  return analysis::plot::ReportStyle(1200) + R"(.ci{color:#666;font-size:.85em}
.null{color:#999}.note{color:#555;font-size:.9em}.caption{color:#444;font-size:.9em}
.figs{display:flex;flex-wrap:wrap;gap:1em;align-items:flex-start}.banner{background:#fff3cd;border:1px solid #e0c36a;padding:.6em 1em}
tr.group td{background:#fafafa;font-style:italic;text-align:left}dl{display:grid;grid-template-columns:max-content auto;gap:.2em 1em}
)";
}

}  // namespace

std::string RenderReport(const Json& summary) {
  const bool log = summary["kind"] == "response_log";
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      "<title>plavis analysis report</title><style>" +
      PageStyle() + "</style></head><body>\n<h1>plavis analysis report</h1>\n";
  if (summary.value("simulated", false)) {
    h += "<p class=\"banner\"><b>Simulated data.</b> Every participant of this log is a virtual "
         "participant (ids starting with “sim-”): these figures describe a model, not people.</p>";
  }
  h += "<dl>";
  if (summary.contains("source"))
    h += "<dt>source</dt><dd>" + plot::Escape(summary["source"].get<std::string>()) + "</dd>";
  if (log) {
    const Json& in = summary["input"];
    const Json& sel = summary["selection"];
    h += "<dt>trials read</dt><dd>" + core::Format("%lld", in["trials"].get<long long>()) +
         " (rows " + core::Format("%lld", in["rows"].get<long long>()) + ", practice excluded " +
         core::Format("%lld", in["practice_excluded"].get<long long>()) + ", incongruent " +
         core::Format("%lld", in["incongruent_trials"].get<long long>()) +
         ")</dd><dt>trials analysed</dt><dd>" + core::Format("%.0f", sel["trials"].get<double>()) +
         " — the stimulus is the " + sel["stimulus"].get<std::string>() +
         " consonant; McGurk "
         "trials " +
         (sel["include_incongruent"].get<bool>() ? "included" : "excluded") + "; practice trials " +
         (sel["include_practice"].get<bool>() ? "included" : "excluded") +
         ". Every section counts these trials, the McGurk table excepted (its incongruent "
         "trials and their congruent references).</dd><dt>participants</dt><dd>" +
         std::to_string(in["participants"].get<long long>()) + "</dd>";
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
  h += McNemarSection(summary);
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

namespace {

/// Writes one file of the staging folder. The folder is swapped into place as a whole
/// (core::AtomicDirectory), so its files need no temporary name of their own, and no fsync
/// each (60-odd of them took most of the time of a report: the output is derived data, and
/// what a failure must never leave is a half-written folder, which the swap rules out).
void WriteStaged(const fs::path& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  out.close();
  if (!out) throw core::Error(path.string() + ": write failed");
}

}  // namespace

void WriteReportFolder(const Json& summary, const fs::path& dir, bool thesis_orientation) {
  core::AtomicDirectory out(dir);
  const fs::path& stage = out.staging();
  fs::create_directories(stage / "confusion");
  const Orientation orientation =
      thesis_orientation ? Orientation::kStimuliAsColumns : Orientation::kStimuliAsRows;
  const auto write_tsv = [&](const std::string& name, const Json& confusion) {
    WriteStaged(stage / "confusion" / (SafeName(name) + ".tsv"),
                FormatCountTable(MatrixFromJson(confusion), orientation));
  };
  for (const auto& c : summary["conditions"]) {
    write_tsv(c["condition"].get<std::string>() + (summary.contains("groups") ? "_pooled" : ""),
              c["confusion"]);
  }
  if (summary.contains("groups")) {
    for (const auto& g : summary["groups"]) {
      std::string name;
      for (const auto& [k, v] : g["by"].items()) {
        name += (name.empty() ? "" : "_") +
                (v.is_number() ? core::Format("%g", v.get<double>()) : v.get<std::string>());
      }
      write_tsv(name.empty() ? "all" : name, g["confusion"]);
    }
  }
  WriteStaged(stage / "summary.json", JsonText(summary) + "\n");
  const std::string html = RenderReport(summary);
  WriteStaged(stage / "report.html", html);
  // The report's figures as standalone SVG files too (figures/01.svg, … in the page's order),
  // for slides and for pages that link the report (the demo's index).
  const std::vector<std::string> figures = TopLevelSvgs(html);
  if (!figures.empty()) fs::create_directories(stage / "figures");
  for (std::size_t k = 0; k < figures.size(); ++k) {
    WriteStaged(stage / "figures" / core::Format("%02zu.svg", k + 1), figures[k]);
  }
  out.Commit();
}

}  // namespace plavis::analysis
