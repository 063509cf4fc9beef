#include "analysis/summary_sections.h"

#include <algorithm>
#include <map>

#include "analysis/comparison.h"
#include "analysis/features.h"
#include "analysis/measures.h"
#include "analysis/pairing.h"
#include "analysis/stat_tests.h"
#include "core/error.h"

namespace plavis::analysis::summary_detail {

using core::Json;

namespace {

const std::vector<std::string>& ValuesOf(const LogCube& cube, const std::string& column) {
  static const std::vector<std::string> kNone = {""};
  const int k = cube.KeyIndex(column);
  return k < 0 ? kNone : cube.key_values[k];
}

/// Rates indexed [participant][condition][snr] (-1: no trials).
std::vector<int> RateIndex(const LogCube& cube, const std::vector<ParticipantRate>& rates) {
  const std::size_t c = ValuesOf(cube, "condition").size(), s = ValuesOf(cube, "snr_db").size();
  std::vector<int> index(cube.trials.participants() * c * s, -1);
  for (std::size_t i = 0; i < rates.size(); ++i) {
    const ParticipantRate& r = rates[i];
    index[(r.participant * c + r.condition) * s + r.snr] = static_cast<int>(i);
  }
  return index;
}

/// Paired t-tests between every two conditions at each SNR (5.4.2.1), Holm within each SNR.
Json PairwiseJson(const LogCube& cube, const WithinSubjectData& data) {
  const auto& conditions = ValuesOf(cube, "condition");
  const auto& snrs = ValuesOf(cube, "snr_db");
  Json pairwise = Json::array();
  for (std::size_t s = 0; s < snrs.size(); ++s) {
    std::vector<Json> tests;
    std::vector<double> ps;
    for (std::size_t a = 0; a < conditions.size(); ++a) {
      for (std::size_t b = a + 1; b < conditions.size(); ++b) {
        std::vector<double> x, y;
        for (const auto& row : data.values) {
          x.push_back(row[a * snrs.size() + s]);
          y.push_back(row[b * snrs.size() + s]);
        }
        Json j = {
            {"snr_db", ValueJson("snr_db", snrs[s])}, {"a", conditions[a]}, {"b", conditions[b]}};
        try {
          const PairedTResult t = PairedTTest(x, y);
          j["mean_difference"] = t.mean_difference;
          j["t"] = t.t;
          j["df"] = t.df;
          j["p"] = t.p;
          ps.push_back(t.p);
        } catch (const core::InputError& e) {
          j["p"] = nullptr;
          j["reason"] = e.what();
          ps.push_back(1.0);  // an untestable comparison counts as not significant in Holm
        }
        tests.push_back(j);
      }
    }
    const std::vector<double> adjusted = HolmAdjust(ps);
    for (std::size_t i = 0; i < tests.size(); ++i) {
      tests[i]["p_holm"] = tests[i]["p"].is_null() ? Json(nullptr) : Json(adjusted[i]);
      pairwise.push_back(tests[i]);
    }
  }
  return pairwise;
}

void AddTable(PairedTable& sum, const PairedTable& part) {
  sum.a += part.a;
  sum.b += part.b;
  sum.c += part.c;
  sum.d += part.d;
  sum.unpaired_a += part.unpaired_a;
  sum.unpaired_b += part.unpaired_b;
}

}  // namespace

Json Value(const Measured& m) { return m.value ? Json(*m.value) : Json(nullptr); }

Json ParticipantRatesJson(const LogCube& cube, const std::vector<ParticipantRate>& rates) {
  const auto& conditions = ValuesOf(cube, "condition");
  const auto& snrs = ValuesOf(cube, "snr_db");
  std::vector<Json> snr_values;
  for (const auto& s : snrs) snr_values.push_back(ValueJson("snr_db", s));
  // Column by column (a data frame: pandas.DataFrame(j), as.data.frame(j) in R), each built
  // as a vector first (nlohmann's push_back on a json array is several times slower).
  std::vector<Json> participant, condition, snr, n, correct, rate;
  for (auto* column : {&participant, &condition, &snr, &n, &correct, &rate}) {
    column->reserve(rates.size());
  }
  for (const ParticipantRate& r : rates) {
    participant.emplace_back(cube.trials.participant(r.participant));
    condition.emplace_back(conditions[r.condition]);
    snr.push_back(snr_values[r.snr]);
    n.emplace_back(r.n);
    correct.emplace_back(r.correct);
    rate.emplace_back(static_cast<double>(r.correct) / static_cast<double>(r.n));
  }
  Json out = Json::object();
  out["participant"] = Json(std::move(participant));
  out["condition"] = Json(std::move(condition));
  out["snr_db"] = Json(std::move(snr));
  out["n"] = Json(std::move(n));
  out["correct"] = Json(std::move(correct));
  out["identification_rate"] = Json(std::move(rate));
  return out;
}

Json AnovaJson(const LogCube& cube, const std::vector<ParticipantRate>& rates) {
  const bool has_snr = cube.KeyIndex("snr_db") >= 0;
  const auto& participants = cube.trials.names();
  const auto& conditions = ValuesOf(cube, "condition");
  const auto& snrs = ValuesOf(cube, "snr_db");
  Json out;
  out["dependent"] = "identification rate (%) per participant";
  if (participants.size() < 2 || conditions.size() < 2) {
    out["result"] = nullptr;
    out["reason"] = "needs at least 2 participants and 2 conditions";
    return out;
  }
  WithinSubjectData data;
  data.factor_names = {"condition"};
  data.levels = {conditions};
  if (has_snr && snrs.size() >= 2) {
    data.factor_names.push_back("snr_db");
    data.levels.push_back(snrs);
  }
  const std::vector<int> index = RateIndex(cube, rates);
  for (std::uint32_t p = 0; p < participants.size(); ++p) {
    std::vector<double> row;
    for (std::uint32_t c = 0; c < conditions.size(); ++c) {
      for (std::uint32_t s = 0; s < snrs.size(); ++s) {
        const int i = index[(p * conditions.size() + c) * snrs.size() + s];
        if (i < 0) {
          out["result"] = nullptr;
          out["reason"] = "participant '" + participants[p] + "' has no trials in condition '" +
                          conditions[c] + (has_snr ? "' at " + snrs[s] + " dB" : "'") +
                          ": the repeated-measures ANOVA needs every cell";
          return out;
        }
        row.push_back(100.0 * static_cast<double>(rates[i].correct) / rates[i].n);
      }
    }
    data.values.push_back(std::move(row));
  }
  RepeatedMeasuresAnova anova;
  try {
    anova = RmAnova(data);
  } catch (const core::InputError& e) {
    out["result"] = nullptr;
    out["reason"] = e.what();
    return out;
  }
  Json effects = Json::array();
  for (const auto& e : anova.effects) {
    effects.push_back({{"effect", e.name},
                       {"df_effect", e.df_effect},
                       {"df_error", e.df_error},
                       {"F", e.F},
                       {"p", e.p},
                       {"partial_eta2", e.partial_eta2},
                       {"gg_epsilon", e.gg_epsilon},
                       {"p_gg", e.p_gg}});
  }
  out["subjects"] = anova.subjects;
  out["effects"] = effects;
  out["pairwise"] = PairwiseJson(cube, data);
  return out;
}

Json SumbyPollackByParticipant(const LogCube& cube, const SharedLabels& labels,
                               const std::string& audio_only) {
  Json rows = Json::array();
  const auto& conditions = ValuesOf(cube, "condition");
  const auto a = static_cast<std::size_t>(
      std::find(conditions.begin(), conditions.end(), audio_only) - conditions.begin());
  ForEachParticipantMatrices(cube, labels,
                             [&](std::uint32_t p, const std::vector<ConfusionMatrix>& matrices) {
                               const Measured t_a = RelativeTransmission(matrices[a]);
                               for (std::size_t c = 0; c < conditions.size(); ++c) {
                                 if (c == a) continue;
                                 const Measured t_av = RelativeTransmission(matrices[c]);
                                 const Measured r = SumbyPollack(t_av, t_a);
                                 Json j = {{"participant", cube.trials.participant(p)},
                                           {"condition", conditions[c]},
                                           {"T_AV", Value(t_av)},
                                           {"T_A", Value(t_a)},
                                           {"R_vc", Value(r)}};
                                 if (!r.value) j["reason"] = r.reason;
                                 rows.push_back(j);
                               }
                             });
  return rows;
}

Json McNemarSectionJson(const LogCube& cube) {
  const auto& conditions = ValuesOf(cube, "condition");
  const bool has_snr = cube.KeyIndex("snr_db") >= 0;
  Json pooled = Json::array(), by_snr = Json::array();
  PairingOptions pairing;
  if (has_snr) pairing.by = {"snr_db"};
  for (std::size_t a = 0; a < conditions.size(); ++a) {
    for (std::size_t b = a + 1; b < conditions.size(); ++b) {
      PairedComparison total;
      for (const PairedComparison& c :
           PairConditions(cube, conditions[a], conditions[b], pairing)) {
        AddTable(total.table, c.table);
        if (!has_snr) continue;
        Json j = McNemarJson(pairing.by, c);
        j["condition_a"] = conditions[a];
        j["condition_b"] = conditions[b];
        by_snr.push_back(j);
      }
      total.test = McNemar(total.table.b, total.table.c);
      Json j = McNemarJson({}, total);
      j["condition_a"] = conditions[a];
      j["condition_b"] = conditions[b];
      pooled.push_back(j);
    }
  }
  std::vector<Json*> family;
  for (auto& t : pooled) family.push_back(&t);
  AddHolm(family);
  std::map<double, std::vector<Json*>> per_snr;
  for (auto& t : by_snr) per_snr[t["snr_db"].get<double>()].push_back(&t);
  for (auto& [snr, tests] : per_snr) AddHolm(tests);
  Json out = {{"success", cube.selection.stimulus == StimulusSide::kAudio
                              ? "the response is the audio consonant"
                              : "the response is the video consonant"},
              {"pooled", pooled}};
  if (has_snr) out["by_snr"] = by_snr;
  return out;
}

Json McGurkJson(const LogCube& cube) {
  Json mcgurk = Json::array();
  for (const McGurkRow& row : McGurkTable(cube)) {
    Json distribution = Json::object();
    for (std::size_t i = 0; i < row.response_counts.size(); ++i) {
      if (row.response_counts[i] > 0) distribution[cube.labels[i]] = row.response_counts[i];
    }
    mcgurk.push_back({{"condition", row.condition},
                      {"vowel", row.vowel},
                      {"audio", row.audio},
                      {"video", row.video},
                      {"incongruent", row.audio != row.video},
                      {"snr_db", ValueJson("snr_db", row.snr_db)},
                      {"n", row.n},
                      {"audio_answers_percent",
                       row.n > 0 ? Json(100 * row.audio_answers / row.n) : Json(nullptr)},
                      {"video_answers_percent",
                       row.n > 0 ? Json(100 * row.video_answers / row.n) : Json(nullptr)},
                      {"responses", distribution}});
  }
  return mcgurk;
}

Json McGurkMcNemarJson(const LogCube& cube) {
  const auto& conditions = ValuesOf(cube, "condition");
  PairingOptions pairing;
  pairing.trials = PairedTrials::kMcGurk;
  pairing.by = {"vowel", "audio_consonant", "video_consonant", "snr_db"};
  Json rows = Json::array();
  for (std::size_t a = 0; a < conditions.size(); ++a) {
    for (std::size_t b = a + 1; b < conditions.size(); ++b) {
      for (const PairedComparison& c :
           PairConditions(cube, conditions[a], conditions[b], pairing)) {
        Json j = McNemarJson({}, c);
        j["condition_a"] = conditions[a];
        j["condition_b"] = conditions[b];
        j["vowel"] = c.values[0];
        j["audio"] = c.values[1];
        j["video"] = c.values[2];
        j["snr_db"] = ValueJson("snr_db", c.values[3]);
        rows.push_back(j);
      }
    }
  }
  std::map<std::string, std::vector<Json*>> families;  // per stimulus and SNR
  for (auto& t : rows) {
    families[t["vowel"].get<std::string>() + "\t" + t["audio"].get<std::string>() + "\t" +
             t["video"].get<std::string>() + "\t" + t["snr_db"].dump()]
        .push_back(&t);
  }
  for (auto& [key, tests] : families) AddHolm(tests);
  // Sorted by stimulus, SNR, then condition pair, as table 5.7 reads.
  std::vector<Json> sorted(rows.begin(), rows.end());
  std::stable_sort(sorted.begin(), sorted.end(), [](const Json& x, const Json& y) {
    const auto snr = [](const Json& j) {
      return j["snr_db"].is_null() ? 0.0 : j["snr_db"].get<double>();
    };
    return std::make_tuple(x["vowel"].get<std::string>(), x["audio"].get<std::string>(),
                           x["video"].get<std::string>(), snr(x)) <
           std::make_tuple(y["vowel"].get<std::string>(), y["audio"].get<std::string>(),
                           y["video"].get<std::string>(), snr(y));
  });
  return sorted;
}

}  // namespace plavis::analysis::summary_detail
