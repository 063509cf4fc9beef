#include "analysis/comparison.h"

#include "core/text.h"

namespace plavis::analysis {

using core::Json;

Json ValueJson(const std::string& column, const std::string& value) {
  if (column != "snr_db") return value;
  const auto number = core::ParseDouble(value);
  return number ? Json(*number) : Json(nullptr);
}

Json McNemarJson(const std::vector<std::string>& by, const PairedComparison& comparison) {
  const PairedTable& t = comparison.table;
  const McNemarResult& m = comparison.test;
  Json j = Json::object();
  for (std::size_t i = 0; i < by.size(); ++i) j[by[i]] = ValueJson(by[i], comparison.values[i]);
  j["pairs"] = t.pairs();
  j["a"] = t.a;
  j["b"] = t.b;
  j["c"] = t.c;
  j["d"] = t.d;
  j["unpaired_a"] = t.unpaired_a;
  j["unpaired_b"] = t.unpaired_b;
  const auto opt = [](const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); };
  j["chi2"] = opt(m.chi2);
  j["p"] = opt(m.p);
  j["chi2_corrected"] = opt(m.chi2_corrected);
  j["p_corrected"] = opt(m.p_corrected);
  j["p_exact"] = m.p_exact;
  if (!m.chi2) {
    j["reason"] = t.pairs() == 0 ? "no pairs" : "no discordant pair (b + c = 0)";
  }
  return j;
}

void AddHolm(const std::vector<Json*>& family) {
  for (const char* key : {"p", "p_corrected", "p_exact"}) {
    std::vector<double> ps;
    for (const Json* t : family) ps.push_back((*t)[key].is_null() ? 1.0 : (*t)[key].get<double>());
    const std::vector<double> adjusted = HolmAdjust(ps);
    for (std::size_t i = 0; i < family.size(); ++i) {
      Json& t = *family[i];
      t[std::string(key) + "_holm"] = t[key].is_null() ? Json(nullptr) : Json(adjusted[i]);
    }
  }
}

Json SelectionJson(const LogCube& cube) {
  double trials = 0;
  for (const auto& cell : cube.cells) {
    if (cube.Selected(cell.audio, cell.video)) trials += cell.count;
  }
  return {{"stimulus", cube.selection.stimulus == StimulusSide::kAudio ? "audio" : "video"},
          {"include_incongruent", cube.selection.include_incongruent},
          {"include_practice", cube.selection.include_practice},
          {"trials", trials}};
}

Json CompareJson(const LogCube& cube, const CompareOptions& options) {
  const std::vector<PairedComparison> comparisons =
      PairConditions(cube, options.a, options.b, options.pairing);
  const bool mcgurk = options.pairing.trials == PairedTrials::kMcGurk;
  Json out;
  out["source"] = cube.source;
  out["condition_a"] = options.a;
  out["condition_b"] = options.b;
  out["trials"] = mcgurk ? "mcgurk" : "selection";
  out["selection"] = SelectionJson(cube);
  out["by"] = options.pairing.by;
  out["success"] = mcgurk ? "the response is the audio consonant (incongruent trials only)"
                   : cube.selection.stimulus == StimulusSide::kAudio
                       ? "the response is the audio consonant"
                       : "the response is the video consonant";
  Json tests = Json::array();
  for (const auto& c : comparisons) tests.push_back(McNemarJson(options.pairing.by, c));
  std::vector<Json*> family;
  for (auto& t : tests) family.push_back(&t);
  AddHolm(family);
  out["tests"] = tests;
  return out;
}

}  // namespace plavis::analysis
