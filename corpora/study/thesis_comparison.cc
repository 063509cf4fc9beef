#include "corpora/study/thesis_comparison.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/text.h"

namespace plavis::study {
using Json = core::Json;

namespace {

const std::vector<std::string> kThesisRanking = {"tex_lin", "tex_cst", "la_lin", "la_cst"};
const char* kLips[4] = {"A", "B", "Pi", "Ps"};

/// The number at `path` in `j`, NaN when a key is missing or the value is not a number.
double Get(const Json& j, std::initializer_list<std::string_view> path) {
  return core::NumberAt(j, path);
}

const Json* Section(const Json& study, const std::string& part, const std::string& look) {
  return core::FindPath(study, {part, look});
}
double VisemeMedian(const Json& s, const std::string& look, const std::string& kind) {
  const Json* v = Section(s, "visemes", look);
  return v ? Get(*v, {"known_pose", "tracks", kind, "rms_mm", "median"}) : std::nan("");
}
double SentenceMedian(const Json& s, const std::string& look, const std::string& kind,
                      const std::string& where) {
  const Json* v = Section(s, "sentences", look);
  return v ? Get(*v, {"tracks", kind, where, "rms_mm", "median"}) : std::nan("");
}
/// The largest of the four lip errors (`key`: lip_mm or lip_rms_mm) under `at`.
double WorstLip(const Json& at, const std::string& key) {
  double worst = std::nan("");
  for (const char* d : kLips) {
    const double v = Get(at, {key, d});
    if (std::isfinite(v)) worst = std::isfinite(worst) ? std::max(worst, v) : v;
  }
  return worst;
}
/// j[key], or null when j is not an object holding it (the const operator[] would throw).
const Json& Sub(const Json& j, const std::string& key) {
  static const Json kNull;
  return j.is_object() && j.contains(key) ? j[key] : kNull;
}
/// A kind's summary in part ("visemes": the known-pose protocol) of a look; null if not studied.
const Json& Track(const Json& study, const std::string& part, const std::string& look,
                  const std::string& kind) {
  const Json& v = Sub(Sub(study, part), look);
  return Sub(part == "visemes" ? Sub(Sub(v, "known_pose"), "tracks") : Sub(v, "tracks"), kind);
}

std::string Mm(double v) { return std::isfinite(v) ? core::Format("%.2f mm", v) : "—"; }

Json Row(const std::string& id, const std::string& figure, const std::string& material,
         const std::string& thesis, const std::vector<double>& values, const std::string& measured,
         const char* verdict) {
  const bool measured_all =
      std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
  Json v = Json::array();
  for (double x : values) v.push_back(std::isfinite(x) ? Json(x) : Json(nullptr));
  return {{"id", id},
          {"figure", figure},
          {"material", material},
          {"thesis", thesis},
          {"values", v},
          {"measured", measured_all ? measured : "—"},
          {"verdict", measured_all ? verdict : kNotStudied}};
}

const char* Below(double measured, double bound) { return measured < bound ? kAsThesis : kWorse; }

/// "a < b" of every listed pair, as a verdict.
const char* Ordered(const std::vector<std::pair<double, double>>& pairs) {
  for (const auto& [a, b] : pairs)
    if (!(a < b)) return kNotAsThesis;
  return kAsThesis;
}

/// The `count` parameters of largest RMS error (σ) of a kind's visemes, worst first, with their
/// errors; empty when not studied.
std::vector<std::pair<std::string, double>> WorstParameters(const Json& track, std::size_t count) {
  std::vector<std::pair<std::string, double>> errors;
  for (const auto& [name, v] : Sub(track, "parameter_rms_sigma").items())
    if (v.is_number()) errors.emplace_back(name, v.get<double>());
  std::stable_sort(errors.begin(), errors.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  errors.resize(std::min(count, errors.size()));
  return errors;
}

/// Fig. 4.2 / 4.8: the parameters the thesis found worst retrieved are the worst here too.
void WorstParameterRows(const Json& s, const std::string& look, Json& rows) {
  const bool beads = look == "beads";
  const std::vector<std::string> expected = beads
                                                ? std::vector<std::string>{"jaw2", "lar1"}
                                                : std::vector<std::string>{"jaw2", "lar1", "lips4"};
  for (const std::string kind : {"tex_lin", "la_lin"}) {
    std::vector<std::string> worst;
    std::vector<double> values;
    std::string measured;
    for (const auto& [p, e] : WorstParameters(Track(s, "visemes", look, kind), expected.size())) {
      measured += (measured.empty() ? "" : ", ") + core::Format("%s %.2f σ", p.c_str(), e);
      worst.push_back(p);
      values.push_back(e);
    }
    if (values.empty()) values.push_back(std::nan(""));
    std::sort(worst.begin(), worst.end());
    rows.push_back(Row(std::string(beads ? "4.2" : "4.8") + "-parameters-" + kind,
                       beads ? "4.2" : "4.8", "held-out visemes, " + look + " (" + kind + ")",
                       beads ? "jaw2 and lar1 the least well retrieved parameters (then lips4)"
                             : "lips4, jaw2 and lar1 not retrieved (the worst parameters)",
                       values, "worst: " + measured, worst == expected ? kAsThesis : kNotAsThesis));
  }
}

void VisemeRows(const Json& s, Json& rows) {
  for (const std::string kind : {"tex_lin", "la_lin"}) {
    const double f = Get(Track(s, "visemes", "beads", kind), {"below_modelling"});
    rows.push_back(Row("4.1-" + kind + "-below", "4.1", "held-out visemes, beads (" + kind + ")",
                       "about half of the visemes below the modelling error", {f},
                       std::isfinite(f) ? core::Format("%.0f %% below", 100 * f) : "—",
                       AboutVerdict(f, 0.5, true)));
  }
  const double tl = VisemeMedian(s, "beads", "tex_lin"), tc = VisemeMedian(s, "beads", "tex_cst");
  const double ll = VisemeMedian(s, "beads", "la_lin"), lc = VisemeMedian(s, "beads", "la_cst");
  rows.push_back(Row("4.1-linear", "4.1", "held-out visemes, beads",
                     "the linear models better than the constant ones (tex_lin < tex_cst, "
                     "la_lin < la_cst)",
                     {tl, tc, ll, lc},
                     "medians tex_lin " + Mm(tl) + ", tex_cst " + Mm(tc) + "; la_lin " + Mm(ll) +
                         ", la_cst " + Mm(lc),
                     Ordered({{tl, tc}, {ll, lc}})));
  for (const std::string kind : {"tex_lin", "la_lin"}) {
    const double lip = WorstLip(Track(s, "visemes", "beads", kind), "lip_rms_mm");
    rows.push_back(Row("4.2-" + kind, "4.2", "held-out visemes, beads (" + kind + ")",
                       "lip descriptors A′ B′ Pi Ps to about 1 mm (RMS)", {lip},
                       "worst of the four " + Mm(lip), AboutVerdict(lip, 1.0)));
  }
  WorstParameterRows(s, "beads", rows);
}

void SentenceRows(const Json& s, Json& rows) {
  const double tl = SentenceMedian(s, "beads", "tex_lin", "centres");
  rows.push_back(Row("4.4-tex_lin", "4.4", "sentences at the acoustic centres, beads (tex_lin)",
                     "median 3D RMS below 1 mm", {tl}, Mm(tl), Below(tl, 1.0)));
  const double ll = SentenceMedian(s, "beads", "la_lin", "centres");
  rows.push_back(Row("4.4-la_lin", "4.4", "sentences at the acoustic centres, beads (la_lin)",
                     "median 3D RMS about 2 mm", {ll}, Mm(ll), AboutVerdict(ll, 2.0)));
  const double lip =
      WorstLip(Sub(Track(s, "sentences", "beads", "tex_lin"), "centres"), "lip_rms_mm");
  rows.push_back(Row("4.5-tex_lin", "4.5", "sentences at the acoustic centres, beads (tex_lin)",
                     "lip descriptors to about 1 mm (RMS)", {lip}, "worst of the four " + Mm(lip),
                     AboutVerdict(lip, 1.0)));
  for (const std::string& kind : kThesisRanking) {
    const double v = VisemeMedian(s, "beads", kind),
                 c = SentenceMedian(s, "beads", kind, "centres");
    rows.push_back(Row("4.4-harder-" + kind, "4.4",
                       "sentences vs held-out visemes, beads (" + kind + ")",
                       "the error on sentences larger than on visemes", {v, c},
                       "sentences " + Mm(c) + ", visemes " + Mm(v), Ordered({{v, c}})));
  }
  for (const std::string& kind : kThesisRanking) {
    const Json& t = Track(s, "sentences", "beads", kind);
    const double e = Get(t, {"evals_per_frame", "mean"});
    rows.push_back(Row("4.2.2.1-evals-" + kind, "4.2.2.1", "sentences, beads (" + kind + ")",
                       "about 300 evaluations of the cost per frame", {e},
                       std::isfinite(e) ? core::Format("%.0f (mean)", e) : "—",
                       AboutVerdict(e, 300)));
    const double fps = Get(t, {"frames_per_second"});
    rows.push_back(Row("4.4-speed-" + kind, "conclusion", "sentences, beads (" + kind + ")",
                       "about 2 frames/s (\"le système fonctionne à environ 2 Hz\")", {fps},
                       std::isfinite(fps) ? core::Format("%.1f frames/s", fps) : "—",
                       AboutVerdict(fps, 2.0, true)));
  }
}

void TeleconferenceRows(const Json& s, Json& rows) {
  WorstParameterRows(s, "teleconference", rows);
  for (const std::string kind : {"tex_lin", "tex_cst", "la_lin"}) {
    const double b = VisemeMedian(s, "beads", kind), t = VisemeMedian(s, "teleconference", kind);
    rows.push_back(Row("4.7-larger-" + kind, "4.7",
                       "held-out visemes, teleconference (" + kind + ")",
                       "medians larger than on the beads visemes", {b, t},
                       "teleconference " + Mm(t) + ", beads " + Mm(b), Ordered({{b, t}})));
  }
  for (const std::string kind : {"tex_lin", "la_lin"}) {
    const double t = VisemeMedian(s, "teleconference", kind);
    const double b = SentenceMedian(s, "beads", kind, "centres");
    const bool same = std::abs(t / b - 1) <= 0.5;
    rows.push_back(Row("4.7-as-sentences-" + kind, "4.7",
                       "held-out visemes, teleconference (" + kind + ")",
                       "medians equivalent to the beads sentences'", {t, b},
                       "teleconference visemes " + Mm(t) + ", beads sentences " + Mm(b),
                       same ? kAsThesis : kNotAsThesis));
  }
  const double tl = SentenceMedian(s, "teleconference", "tex_lin", "centres");
  const double tc = SentenceMedian(s, "teleconference", "tex_cst", "centres");
  const double ll = SentenceMedian(s, "teleconference", "la_lin", "centres");
  rows.push_back(Row("4.10", "4.10", "sentences at the acoustic centres, teleconference",
                     "tex_lin and la_lin much better than tex_cst", {tl, tc, ll},
                     "tex_lin " + Mm(tl) + ", la_lin " + Mm(ll) + ", tex_cst " + Mm(tc),
                     Ordered({{tl, tc}, {ll, tc}})));
  const double lc = SentenceMedian(s, "teleconference", "la_cst", "centres");
  Json row = Row("4.3-la_cst", "4.3", "sentences at the acoustic centres, teleconference (la_cst)",
                 "not evaluated (\"la_cst qui s'était déjà révélé insuffisant pour « billes » n'a "
                 "pas été évalué\")",
                 {lc}, Mm(lc), kThesisDidNot);
  rows.push_back(row);
}

}  // namespace

const char* AboutVerdict(double measured, double about, bool higher_is_better) {
  if (measured >= about / 1.5 && measured <= about * 1.5) return kAsThesis;
  const bool lower = measured < about / 1.5;
  return lower != higher_is_better ? kBetter : kWorse;
}

Json CompareWithThesis(const Json& study) {
  Json rows = Json::array();
  VisemeRows(study, rows);
  SentenceRows(study, rows);
  TeleconferenceRows(study, rows);
  return {{"rows", rows}, {"ranking", RankingJson(study)}, {"targets", TargetsJson(study)}};
}

}  // namespace plavis::study
