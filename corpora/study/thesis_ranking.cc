// The ranking and the targets of thesis_comparison.h.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/text.h"
#include "corpora/study/sentence_summary.h"
#include "corpora/study/thesis_comparison.h"

namespace plavis::study {
using Json = core::Json;

namespace {

struct Material {
  const char* name;
  const char* part;   // visemes | sentences
  const char* where;  // the statistic's place in a track's summary
  const char* row;    // the per-sentence row's key
};
const Material kMaterials[] = {
    {"visemes", "visemes", "", ""},
    {"sentences_centres", "sentences", "centres", "centres_rms_median_mm"},
    {"sentences_frames", "sentences", "frames", "rms_median_mm"}};

const Json* Tracks(const Json& study, const Material& m, const std::string& look) {
  if (std::string(m.part) == "visemes")
    return core::FindPath(study, {m.part, look, "known_pose", "tracks"});
  const Json* tracks = core::FindPath(study, {m.part, look, "tracks"});
  return tracks != nullptr && tracks->is_object() ? tracks : nullptr;
}

double Median(const Json& tracks, const Material& m, const std::string& kind) {
  if (std::string(m.part) == "visemes") return core::NumberAt(tracks, {kind, "rms_mm", "median"});
  return core::NumberAt(tracks, {kind, m.where, "rms_mm", "median"});
}

/// Per item (viseme or sentence) errors of a kind.
std::vector<double> Items(const Json& study, const Material& m, const std::string& look,
                          const std::string& kind) {
  std::vector<double> out;
  if (std::string(m.part) == "visemes") {
    const Json* values =
        core::FindPath(study, {"visemes", look, "known_pose", "tracks", kind, "values"});
    if (values == nullptr || !values->is_array()) return out;
    for (const Json& x : *values) out.push_back(x.is_number() ? x.get<double>() : std::nan(""));
    return out;
  }
  const Json* rows = core::FindPath(study, {"sentences", look, "sentences"});
  if (rows == nullptr || !rows->is_array()) return out;
  for (const Json& row : *rows) out.push_back(core::NumberAt(row, {"tracks", kind, m.row}));
  return out;
}

/// Why "a < b" does not hold: b's lead and on how many items b is better (`reversed`).
std::string Why(const std::string& a, const std::string& b, double ma, double mb, int reversed,
                int of, const char* items) {
  std::string why = core::Format("%s's median is %.2f mm below %s's; %s is better on %d of %d %s",
                                 b.c_str(), ma - mb, a.c_str(), b.c_str(), reversed, of, items);
  const double share = of > 0 ? static_cast<double>(reversed) / of : 0;
  if (share >= 0.4 && share <= 0.6)
    why += ": the two are not told apart on this material (about as often better as worse)";
  else
    why += ": consistently reversed";
  return why;
}

Json Pair(const Json& study, const Material& m, const std::string& look, const Json& tracks,
          const std::string& a, const std::string& b) {
  const double ma = Median(tracks, m, a), mb = Median(tracks, m, b);
  const std::vector<double> ia = Items(study, m, look, a), ib = Items(study, m, look, b);
  int wins = 0, losses = 0, of = 0;
  for (std::size_t i = 0; i < std::min(ia.size(), ib.size()); ++i) {
    if (!std::isfinite(ia[i]) || !std::isfinite(ib[i])) continue;
    ++of;
    wins += ia[i] < ib[i];
    losses += ib[i] < ia[i];
  }
  const bool reproduced = ma < mb;
  const char* items = std::string(m.part) == "visemes" ? "visemes" : "sentences";
  return {{"better", a},
          {"worse", b},
          {"medians_mm", {ma, mb}},
          {"wins", wins},
          {"of", of},
          {"reproduced", reproduced},
          {"why", reproduced ? "" : Why(a, b, ma, mb, losses, of, items)}};
}

std::vector<std::pair<std::string, std::string>> ThesisPairs(const std::string& look) {
  if (look == "teleconference") return {{"tex_lin", "tex_cst"}, {"la_lin", "tex_cst"}};
  return {{"tex_lin", "tex_cst"}, {"tex_cst", "la_lin"}, {"la_lin", "la_cst"}};
}

Json LookRanking(const Json& study, const Material& m, const std::string& look) {
  const Json* tracks = Tracks(study, m, look);
  if (!tracks) return nullptr;
  std::vector<std::pair<double, std::string>> order;
  for (const auto& [kind, t] : tracks->items()) order.emplace_back(Median(*tracks, m, kind), kind);
  std::stable_sort(order.begin(), order.end());
  Json measured = Json::array(), pairs = Json::array(), thesis = Json::array();
  for (const auto& [median, kind] : order) measured.push_back(kind);
  bool all = true;
  for (const auto& [a, b] : ThesisPairs(look)) {
    if (!tracks->contains(a) || !tracks->contains(b)) continue;
    thesis.push_back(a + " < " + b);
    pairs.push_back(Pair(study, m, look, *tracks, a, b));
    all = all && pairs.back()["reproduced"].get<bool>();
  }
  return {{"thesis", thesis},
          {"measured", measured},
          {"reproduced", all && !pairs.empty()},
          {"pairs", pairs}};
}

double SentenceValue(const Json& study, const std::string& look, const std::string& kind,
                     std::initializer_list<std::string> path) {
  const Json* at = core::FindPath(study, {"sentences", look, "tracks", kind});
  for (const std::string& key : path) {
    if (at == nullptr) break;
    at = core::FindPath(*at, {key});
  }
  return at != nullptr && at->is_number() ? at->get<double>() : std::nan("");
}

}  // namespace

Json RankingJson(const Json& study) {
  Json out = Json::object();
  for (const std::string look : {"beads", "teleconference"}) {
    Json per = Json::object();
    for (const Material& m : kMaterials) {
      Json r = LookRanking(study, m, look);
      if (!r.is_null()) per[m.name] = r;
    }
    if (!per.empty()) out[look] = per;
  }
  return out;
}

Json TargetsJson(const Json& study) {
  Json out = Json::array();
  const auto add = [&](const std::string& id, const std::string& target, const std::string& look,
                       double value, bool met) {
    out.push_back({{"id", id},
                   {"target", target},
                   {"look", look},
                   {"value", std::isfinite(value) ? Json(value) : Json(nullptr)},
                   {"met", std::isfinite(value) ? Json(met) : Json(nullptr)}});
  };
  for (const std::string look : {"beads", "teleconference"}) {
    const double bound = look == "beads" ? 1.0 : 1.3;
    const double tl = SentenceValue(study, look, "tex_lin", {"frames", "rms_mm", "median"});
    add("tex_lin-median-" + look, core::Format("tex_lin median 3D RMS ≤ %.1f mm", bound), look, tl,
        tl <= bound);
    const double ll = SentenceValue(study, look, "la_lin", {"frames", "rms_mm", "median"});
    add("la_lin-median-" + look, "la_lin median 3D RMS ≤ 1.5 mm", look, ll, ll <= 1.5);
    double lip = std::nan("");
    for (const char* d : {"A", "B", "Pi", "Ps"}) {
      const double v = SentenceValue(study, look, "tex_lin", {"frames", "lip_mm", d});
      if (std::isfinite(v)) lip = std::isfinite(lip) ? std::max(lip, v) : v;
    }
    add("tex_lin-lips-" + look,
        "tex_lin lip descriptors within 1 mm (median |error|, worst of A′ B′ Pi Ps)", look, lip,
        lip <= 1.0);
    const double lost = SentenceValue(study, look, "tex_lin", {"frames_above_3mm"});
    add("tex_lin-lost-" + look, core::Format("no tex_lin frame above %.0f mm", kLostTrackMm), look,
        lost, lost == 0);
  }
  return out;
}

}  // namespace plavis::study
