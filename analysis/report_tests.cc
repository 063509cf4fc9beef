// The statistical tests' sections of report.html (report_html.h): the ANOVA and its paired
// t-tests, McNemar's tests, the McGurk table.

#include <algorithm>
#include <map>
#include <vector>

#include "analysis/report_html.h"

namespace plavis::analysis::report_html {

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
    h += "<tr><td>" + SnrText(t["snr_db"]) + "</td><td>" + plot::Escape(t["a"].get<std::string>()) +
         " − " + plot::Escape(t["b"].get<std::string>()) + "</td><td>" +
         Num(t.value("mean_difference", Json()), 1) + "</td><td>" + Num(t.value("t", Json()), 2) +
         "</td><td>" + Num(t.value("df", Json()), 0) + "</td><td>" + Num(t["p"], 4) + "</td><td>" +
         Num(t["p_holm"], 4) + "</td></tr>";
  }
  return h + "</tbody></table>\n";
}

namespace {

/// One row of a McNemar table: the counts, the three p and their Holm adjustments.
std::string McNemarCells(const Json& t) {
  return "<td>" + Num(t["pairs"], 0) + "</td><td>" + Num(t["b"], 0) + "</td><td>" + Num(t["c"], 0) +
         "</td><td>" + Num(t["chi2"], 2) + "</td><td>" + PValue(t["p"]) + "</td><td>" +
         PValue(t["p_corrected"]) + "</td><td>" + PValue(t["p_exact"]) + "</td><td>" +
         PValue(t["p_holm"]) + "</td><td>" + PValue(t["p_exact_holm"]) + "</td>";
}

constexpr const char* kMcNemarHead =
    "<th>pairs</th><th>b</th><th>c</th><th>χ²(1)</th><th>p</th><th>p (corrected)</th>"
    "<th>p (exact)</th><th>p (Holm)</th><th>p exact (Holm)</th>";

std::string McGurkMcNemarTable(const Json& summary) {
  if (!summary.contains("mcgurk_mcnemar") || summary["mcgurk_mcnemar"].empty()) return "";
  std::string h =
      "<h3>McNemar between conditions on the McGurk stimuli (success: the audio consonant; "
      "Holm within each stimulus and SNR)</h3><table><thead><tr><th>audio–video</th>"
      "<th>SNR (dB)</th><th>comparison</th>" +
      std::string(kMcNemarHead) + "</tr></thead><tbody>";
  for (const auto& t : summary["mcgurk_mcnemar"]) {
    const std::string v = t["vowel"].get<std::string>();
    h += "<tr><td>" +
         plot::Escape(v + t["audio"].get<std::string>() + v + "–" + v +
                      t["video"].get<std::string>() + v) +
         "</td><td>" + SnrText(t["snr_db"]) + "</td><td>" +
         plot::Escape(t["condition_a"].get<std::string>() + " − " +
                      t["condition_b"].get<std::string>()) +
         "</td>" + McNemarCells(t) + "</tr>";
  }
  return h + "</tbody></table>\n";
}

}  // namespace

std::string McNemarSection(const Json& summary) {
  if (!summary.contains("mcnemar")) return "";
  const Json& m = summary["mcnemar"];
  std::string h =
      "<h2>McNemar's tests between conditions (footnote 62)</h2>\n<p>Pairs: the same "
      "participant, vowel, consonants and SNR in both conditions; success: " +
      plot::Escape(m["success"].get<std::string>()) +
      ". b: pairs where only the first condition succeeds, c: only the second. χ² = (b − c)² / "
      "(b + c), without correction (the thesis), with Edwards' correction, and the exact "
      "binomial p; Holm over the condition pairs (pooled, and at each SNR).</p>";
  if (m["pooled"].empty()) return h + "<p class=\"note\">Fewer than two conditions.</p>";
  h += "<table><thead><tr><th>SNR (dB)</th><th>comparison</th>" + std::string(kMcNemarHead) +
       "</tr></thead><tbody>";
  const auto row = [&](const Json& t, const std::string& snr) {
    h += "<tr><td>" + snr + "</td><td>" +
         plot::Escape(t["condition_a"].get<std::string>() + " − " +
                      t["condition_b"].get<std::string>()) +
         "</td>" + McNemarCells(t) + "</tr>";
  };
  for (const auto& t : m["pooled"]) row(t, "all");
  if (m.contains("by_snr")) {  // SNR by SNR, as the Holm families
    std::vector<const Json*> tests;
    for (const auto& t : m["by_snr"]) tests.push_back(&t);
    std::stable_sort(tests.begin(), tests.end(), [](const Json* x, const Json* y) {
      return (*x)["snr_db"].get<double>() < (*y)["snr_db"].get<double>();
    });
    for (const Json* t : tests) row(*t, SnrText((*t)["snr_db"]));
  }
  return h + "</tbody></table>\n";
}

std::string McGurkSection(const Json& summary) {
  if (!summary.contains("mcgurk")) return "";
  const Json& rows = summary["mcgurk"];
  std::string h = "<h2>McGurk stimuli (tables 5.5-5.7)</h2>\n";
  if (rows.empty())
    return h + "<p class=\"note\">No incongruent (audio ≠ video) trials in this log.</p>";
  std::vector<Json> snrs;  // numbers, or null when the log has no snr_db
  for (const auto& r : rows) {
    if (std::find(snrs.begin(), snrs.end(), r["snr_db"]) == snrs.end()) snrs.push_back(r["snr_db"]);
  }
  std::sort(snrs.begin(), snrs.end(), [](const Json& a, const Json& b) {
    return (a.is_null() ? 0.0 : a.get<double>()) < (b.is_null() ? 0.0 : b.get<double>());
  });
  h += "<p>% of answers equal to the audio consonant (n per cell in the tooltip).</p>"
       "<table><thead><tr><th>condition</th><th>audio–video</th>";
  for (const auto& s : snrs) h += "<th>" + SnrText(s) + " dB</th>";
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
  return h + "</tbody></table>\n" + McGurkMcNemarTable(summary);
}

}  // namespace plavis::analysis::report_html
