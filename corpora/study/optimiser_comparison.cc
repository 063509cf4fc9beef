// The optimiser study's comparison, table and figure (optimiser_study.h).
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "analysis/plot.h"
#include "core/error.h"
#include "core/text.h"
#include "corpora/study/optimiser_study.h"
#include "corpora/study/sentence_summary.h"

namespace plavis::study {
using Json = core::Json;
namespace plot = analysis::plot;

namespace {

/// Sentence medians closer than this count as equally accurate (the precision the study's
/// figures are given to), and time decides.
constexpr double kSameAccuracyMm = 0.01;

double Number(const Json& v) { return v.is_number() ? v.get<double>() : NAN; }

Json NumberOrNull(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

/// "la_lin-levenberg-marquardt" → {"la_lin", "levenberg-marquardt"}; a kind alone → nelder-mead.
std::pair<std::string, std::string> SplitTrack(const std::string& track) {
  const auto dash = track.find('-');
  if (dash == std::string::npos)
    return {track, tracker::OptimiserName(tracker::Optimiser::kNelderMead)};
  return {track.substr(0, dash), track.substr(dash + 1)};
}

Json Row(const std::string& look, const std::string& material, const std::string& track,
         const Json& t, int frames, double neutral) {
  const auto [kind, optimiser] = SplitTrack(track);
  const double fps = Number(t.value("frames_per_second", Json()));
  const Json& rms = t.contains("frames") ? t["frames"]["rms_mm"] : t["rms_mm"];
  return {{"look", look},
          {"material", material},
          {"kind", kind},
          {"optimiser", optimiser},
          {"track", track},
          {"frames", frames},
          {"rms_mm", {{"median", rms["median"]}, {"p90", rms["p90"]}, {"max", rms["max"]}}},
          {"neutral_rms_mm_median", NumberOrNull(neutral)},
          {"evals_per_frame",
           {{"mean", t["evals_per_frame"]["mean"]}, {"median", t["evals_per_frame"]["median"]}}},
          {"ms_per_frame", NumberOrNull(fps > 0 ? 1000 / fps : NAN)},
          {"frames_at_budget", t.value("frames_at_budget", Json())}};
}

/// The sentences of `look` whose median 3D RMS for `track` is above kLostTrackMm (lost).
int SentencesLost(const Json& study, const std::string& look, const std::string& track) {
  int lost = 0;
  for (const Json& row : study.at("sentences").at(look).at("sentences"))
    lost += !(Number(row["tracks"][track]["rms_median_mm"]) <= kLostTrackMm);
  return lost;
}

/// Per look and kind that both optimisers fitted: the sentence medians, times, lost sentences,
/// and the better of the two (the lower median; within kSameAccuracyMm, the faster).
Json Cells(const Json& study, const Json& rows) {
  Json cells = Json::array();
  for (const Json& nm : rows) {
    if (nm["material"] != "sentences" || nm["optimiser"] != "nelder-mead") continue;
    for (const Json& lm : rows) {
      if (lm["material"] != "sentences" || lm["optimiser"] != "levenberg-marquardt" ||
          lm["look"] != nm["look"] || lm["kind"] != nm["kind"])
        continue;
      const double a = Number(nm["rms_mm"]["median"]), b = Number(lm["rms_mm"]["median"]);
      const double ta = Number(nm["ms_per_frame"]), tb = Number(lm["ms_per_frame"]);
      const bool same = std::abs(a - b) < kSameAccuracyMm;
      const bool lm_wins = same ? tb < ta : b < a;
      const std::string look = nm["look"];
      cells.push_back({{"look", look},
                       {"kind", nm["kind"]},
                       {"rms_mm_median", {{"nelder-mead", a}, {"levenberg-marquardt", b}}},
                       {"ms_per_frame", {{"nelder-mead", ta}, {"levenberg-marquardt", tb}}},
                       {"sentences_lost",
                        {{"nelder-mead", SentencesLost(study, look, nm["track"])},
                         {"levenberg-marquardt", SentencesLost(study, look, lm["track"])}}},
                       {"winner", lm_wins ? "levenberg-marquardt" : "nelder-mead"},
                       {"decided_by", same ? "time" : "accuracy"}});
    }
  }
  return cells;
}

/// Accuracy first: the lower mean over the cells of the sentence medians; within
/// kSameAccuracyMm, the lower mean time per frame. Whether it is the tracker's default.
Json Verdict(const Json& cells) {
  double rms[2] = {0, 0}, ms[2] = {0, 0};
  int won = 0;
  const char* names[2] = {"nelder-mead", "levenberg-marquardt"};
  for (const Json& c : cells) {
    for (int i = 0; i < 2; ++i) {
      rms[i] += Number(c["rms_mm_median"][names[i]]) / static_cast<double>(cells.size());
      ms[i] += Number(c["ms_per_frame"][names[i]]) / static_cast<double>(cells.size());
    }
    won += c["winner"] == names[1];
  }
  const bool same = !(std::abs(rms[0] - rms[1]) >= kSameAccuracyMm);
  const std::string winner = names[(same ? ms[1] < ms[0] : rms[1] < rms[0]) ? 1 : 0];
  const std::string current = tracker::OptimiserName(tracker::TrackOptions{}.method);
  return {{"winner", winner},
          {"decided_by", same ? "time" : "accuracy"},
          {"mean_rms_mm_median", {{names[0], rms[0]}, {names[1], rms[1]}}},
          {"mean_ms_per_frame", {{names[0], ms[0]}, {names[1], ms[1]}}},
          {"cells_won", {{names[0], static_cast<int>(cells.size()) - won}, {names[1], won}}},
          {"default", current},
          {"default_kept", winner == current},
          {"rule", core::Format("accuracy first: the lower mean, over the looks and local models, "
                                "of the sentences' median 3D RMS over every frame; within "
                                "%.2f mm, the lower mean time per frame",
                                kSameAccuracyMm)}};
}

}  // namespace

Json CompareOptimisers(const Json& study) {
  Json rows = Json::array();
  const Json& tracks = study.at("settings").at("tracks");
  for (const auto& [look, s] : study.at("sentences").items()) {
    const double neutral = Number(s["neutral"]["frames"]["rms_mm"]["median"]);
    for (const Json& name : tracks) {
      const std::string track = name.get<std::string>();
      rows.push_back(Row(look, "sentences", track, s.at("tracks").at(track),
                         s.at("frames").get<int>(), neutral));
    }
  }
  for (const auto& [look, v] : study.at("visemes").items()) {
    const double neutral = Number(v["neutral"]["rms_mm"]["median"]);
    const int count = static_cast<int>(v.at("visemes").size());
    for (const char* protocol : {"known_pose", "estimated_pose"}) {
      for (const Json& name : tracks) {
        const std::string track = name.get<std::string>();
        rows.push_back(Row(look, std::string("visemes_") + protocol, track,
                           v.at(protocol).at("tracks").at(track), count, neutral));
      }
    }
  }
  const Json cells = Cells(study, rows);
  return {{"rows", rows}, {"cells", cells}, {"verdict", Verdict(cells)}};
}

std::string OptimiserTable(const Json& comparison) {
  const auto cell = [](const Json& v, const char* format) {
    return v.is_number() ? core::Format(format, v.get<double>()) : std::string("NA");
  };
  std::string out =
      "look\tmaterial\tkind\toptimiser\tframes\trms_median_mm\trms_p90_mm\trms_max_mm\t"
      "neutral_median_mm\tevals_mean\tevals_median\tms_per_frame\tframes_at_budget\n";
  for (const Json& r : comparison.at("rows")) {
    out +=
        core::Format("%s\t%s\t%s\t%s\t%d\t", r["look"].get<std::string>().c_str(),
                     r["material"].get<std::string>().c_str(), r["kind"].get<std::string>().c_str(),
                     r["optimiser"].get<std::string>().c_str(), r["frames"].get<int>());
    out += cell(r["rms_mm"]["median"], "%.3f") + "\t" + cell(r["rms_mm"]["p90"], "%.3f") + "\t" +
           cell(r["rms_mm"]["max"], "%.3f") + "\t" + cell(r["neutral_rms_mm_median"], "%.3f") +
           "\t" + cell(r["evals_per_frame"]["mean"], "%.1f") + "\t" +
           cell(r["evals_per_frame"]["median"], "%.1f") + "\t" + cell(r["ms_per_frame"], "%.2f") +
           "\t" + cell(r["frames_at_budget"], "%.0f") + "\n";
  }
  return out;
}

namespace {

std::optional<double> Finite(double v) {
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

/// One panel: a value of the rows of `material` per "look kind", one series per optimiser,
/// and the neutral posture's median as a series when `neutral`.
std::string Panel(const Json& rows, const std::string& material, const std::string& title,
                  const std::string& y_label, const std::function<double(const Json&)>& value,
                  bool neutral) {
  plot::DotPlot p;
  p.title = title;
  p.x_label = "look, appearance model";
  p.y_label = y_label;
  p.series_names = {"nelder-mead", "levenberg-marquardt"};
  if (neutral) p.series_names.push_back("neutral posture");
  p.values.resize(p.series_names.size());
  for (const Json& r : rows) {
    if (r["material"] != material || r["optimiser"] != "nelder-mead") continue;
    p.categories.push_back(r["look"].get<std::string>() + " " + r["kind"].get<std::string>());
    p.values[0].push_back(Finite(value(r)));
    std::optional<double> lm;
    for (const Json& q : rows)
      if (q["material"] == material && q["look"] == r["look"] && q["kind"] == r["kind"] &&
          q["optimiser"] == "levenberg-marquardt")
        lm = Finite(value(q));
    p.values[1].push_back(lm);
    if (neutral) p.values[2].push_back(Finite(Number(r["neutral_rms_mm_median"])));
  }
  p.y_min = 0;
  p.width = 640;
  p.height = 300;
  return plot::RenderDotPlot(p);
}

/// `svg` (one <svg ...> element) placed at y in a larger figure.
std::string PlacedAt(const std::string& svg, int y) {
  const auto at = svg.find("<svg");
  if (at == std::string::npos) throw core::Error("optimiser figure: not an SVG element");
  return svg.substr(0, at) + core::Format("<svg x=\"0\" y=\"%d\"", y) + svg.substr(at + 4);
}

}  // namespace

std::string OptimiserFigure(const Json& comparison) {
  const Json& rows = comparison.at("rows");
  const std::vector<std::string> panels = {
      Panel(
          rows, "sentences", "Sentences: evaluations per frame (mean)", "evaluations",
          [](const Json& r) { return Number(r["evals_per_frame"]["mean"]); }, false),
      Panel(
          rows, "sentences", "Sentences: time per frame (end to end)", "ms per frame",
          [](const Json& r) { return Number(r["ms_per_frame"]); }, false),
      Panel(
          rows, "sentences", "Sentences: median 3D RMS error over every frame", "3D RMS error (mm)",
          [](const Json& r) { return Number(r["rms_mm"]["median"]); }, true),
      Panel(
          rows, "visemes_known_pose", "Held-out visemes, pose known: median 3D RMS error",
          "3D RMS error (mm)", [](const Json& r) { return Number(r["rms_mm"]["median"]); }, true)};
  constexpr int kPanel = 300, kWidth = 640;
  std::string svg = core::Format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d "
      "%d\">\n"
      "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
      kWidth, kPanel * static_cast<int>(panels.size()), kWidth,
      kPanel * static_cast<int>(panels.size()));
  for (std::size_t i = 0; i < panels.size(); ++i)
    svg += PlacedAt(panels[i], kPanel * static_cast<int>(i)) + "\n";
  return svg + "</svg>\n";
}

}  // namespace plavis::study
