#include "analysis/summary.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "analysis/comparison.h"
#include "analysis/participants.h"
#include "analysis/stat_tests.h"
#include "analysis/summary_sections.h"
#include "core/error.h"
#include "core/text.h"

namespace plavis::analysis {

using core::Json;

void SummaryOptions::Check() const {
  if (!(cut_height >= 0 && cut_height <= 1)) {
    throw core::InputError("--cut: expected a dissimilarity between 0 and 1, got " +
                           core::FormatNumber(cut_height));
  }
  bootstrap.Check();
}

namespace {

using summary_detail::Value;

void PutMeasured(Json& out, Json& reasons, const char* key, const Measured& m) {
  out[key] = Value(m);
  if (!m.value) reasons[key] = m.reason;
}

Json IntervalJson(const Interval& i) {
  if (!i.low) return nullptr;
  return Json::array({*i.low, *i.high});
}

/// A group's participant-bootstrap intervals, or why it has none.
struct GroupIntervals {
  BootstrapIntervals intervals;
  std::string reason;  ///< non-empty: the intervals are null for this reason
};

/// Measures + bootstrap intervals + per-feature T of one matrix. The intervals are the trial
/// bootstrap's unless `participant` gives them.
Json FullMeasures(const ConfusionMatrix& m, const FeatureTable& inventory,
                  const SummaryOptions& options, const GroupIntervals* participant) {
  const MatrixMeasures measures = ComputeMeasures(m);
  Json j = MeasuresToJson(measures);
  j.erase("labels");
  std::string interval_reason;
  if (measures.n <= 0) {
    interval_reason = "no trials";
  } else if (participant != nullptr && !participant->reason.empty()) {
    interval_reason = participant->reason;
  } else {
    const BootstrapIntervals b =
        participant != nullptr ? participant->intervals : Bootstrap(m, options.bootstrap);
    j["ci95_identification_rate"] = IntervalJson(b.identification_rate);
    j["ci95_T"] = IntervalJson(b.T);
    if (!b.T.low) {
      j["null_reasons"]["ci95_T"] = measures.T.has_value()
                                        ? "no replicate has a defined T"
                                        : "T is undefined (" + measures.T.reason + ")";
    }
  }
  if (!interval_reason.empty()) {
    j["ci95_identification_rate"] = nullptr;
    j["ci95_T"] = nullptr;
    j["null_reasons"]["ci95_identification_rate"] = interval_reason;
    j["null_reasons"]["ci95_T"] = interval_reason;
  }
  Json features = Json::object();
  Json feature_reasons = Json::object();
  for (const auto& f : TransmissionByFeature(m, inventory)) {
    features[f.feature] = Value(f.measures.T);
    if (!f.measures.T.value) feature_reasons[f.feature] = f.measures.T.reason;
  }
  j["feature_T"] = features;
  if (!feature_reasons.empty()) j["feature_T_null_reasons"] = feature_reasons;
  return j;
}

/// The perceptual confusion tree of a matrix (5.4.2.5), or null with a reason.
Json TreeJson(const ConfusionMatrix& m, const SummaryOptions& options) {
  if (m.Total() <= 0) return Json{{"tree", nullptr}, {"reason", "no trials"}};
  if (m.stimuli.size() < 2) return Json{{"tree", nullptr}, {"reason", "fewer than 2 stimuli"}};
  const Eigen::MatrixXd s = Similarity(m);
  const Eigen::MatrixXd d = Dissimilarity(s);
  const Dendrogram tree = Cluster(d, m.stimuli, options.tree_linkage);
  const std::vector<int> classes = CutTree(tree, options.cut_height);
  Json j = DendrogramToJson(tree);
  j["method"] = LinkageName(options.tree_linkage);
  j["similarity"] = MatrixToJson(s);
  j["dissimilarity"] = MatrixToJson(d);
  j["cut_height"] = options.cut_height;
  j["classes"] = classes;
  j["class_count"] = classes.empty() ? 0 : *std::max_element(classes.begin(), classes.end());
  return j;
}

Json ConfusionJson(const ConfusionMatrix& m) {
  return Json{
      {"stimuli", m.stimuli}, {"responses", m.responses}, {"counts", MatrixToJson(m.counts)}};
}

bool IsSimulated(const LogCube& cube) {
  const auto& participants = cube.trials.names();
  return !participants.empty() &&
         std::all_of(participants.begin(), participants.end(),
                     [](const std::string& p) { return p.rfind("sim-", 0) == 0; });
}

const std::vector<std::string>& ValuesOf(const LogCube& cube, const std::string& column) {
  static const std::vector<std::string> kNone = {""};
  const int k = cube.KeyIndex(column);
  return k < 0 ? kNone : cube.key_values[k];
}

Json SumbyPollackRows(const std::vector<Group>& groups, std::size_t condition_position,
                      const std::string& audio_only, const std::vector<std::string>& other_keys) {
  // groups are ordered with condition at `condition_position`; find, for each group of an AV
  // condition, the audio-only group with the same other values.
  Json rows = Json::array();
  for (const Group& av : groups) {
    if (av.values[condition_position] == audio_only) continue;
    for (const Group& a : groups) {
      bool same = a.values[condition_position] == audio_only;
      for (std::size_t i = 0; same && i < a.values.size(); ++i) {
        if (i != condition_position && a.values[i] != av.values[i]) same = false;
      }
      if (!same) continue;
      const Measured t_av = ComputeMeasures(av.matrix).T;
      const Measured t_a = ComputeMeasures(a.matrix).T;
      const Measured r = SumbyPollack(t_av, t_a);
      Json j;
      for (std::size_t i = 0; i < av.values.size(); ++i) {
        j[i == condition_position ? std::string("condition") : other_keys[i]] =
            ValueJson(other_keys[i], av.values[i]);
      }
      j["T_AV"] = Value(t_av);
      j["T_A"] = Value(t_a);
      j["R_vc"] = Value(r);
      if (!r.value) j["reason"] = r.reason;
      rows.push_back(j);
    }
  }
  return rows;
}

}  // namespace

Json MatrixToJson(const Eigen::MatrixXd& m) {
  Json rows = Json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    Json row = Json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

Json MeasuresToJson(const MatrixMeasures& m) {
  Json j;
  Json reasons = Json::object();
  j["labels"] = nullptr;
  j["n"] = m.n;
  PutMeasured(j, reasons, "identification_rate", m.identification_rate);
  PutMeasured(j, reasons, "error_rate", m.error_rate);
  PutMeasured(j, reasons, "H_s", m.H_s);
  PutMeasured(j, reasons, "H_r", m.H_r);
  PutMeasured(j, reasons, "H_M", m.H_M);
  PutMeasured(j, reasons, "H_error", m.H_error);
  PutMeasured(j, reasons, "I", m.I);
  PutMeasured(j, reasons, "T", m.T);
  PutMeasured(j, reasons, "error_dispersion", m.error_dispersion);
  PutMeasured(j, reasons, "I_miller_madow", m.I_miller_madow);
  PutMeasured(j, reasons, "T_miller_madow", m.T_miller_madow);
  Json rates = Json::array();
  for (const auto& r : m.stimulus_rate) rates.push_back(Value(r));
  j["stimulus_rate"] = rates;
  j["null_reasons"] = reasons;
  return j;
}

Json DendrogramToJson(const Dendrogram& tree) {
  Json merge = Json::array();
  for (const auto& m : tree.merge) merge.push_back({m[0], m[1]});
  return Json{
      {"labels", tree.labels}, {"merge", merge}, {"height", tree.height}, {"order", tree.order}};
}

Dendrogram DendrogramFromJson(const Json& json) {
  Dendrogram tree;
  tree.labels = json.at("labels").get<std::vector<std::string>>();
  for (const auto& m : json.at("merge"))
    tree.merge.push_back({m.at(0).get<int>(), m.at(1).get<int>()});
  tree.height = json.at("height").get<std::vector<double>>();
  tree.order = json.at("order").get<std::vector<int>>();
  return tree;
}

namespace {

/// One grouping of the log: its groups and their measures (computed once even when two
/// sections show the same grouping; the default --by is condition × SNR, as the curves).
struct Grouping {
  std::vector<std::string> columns;
  std::vector<Group> groups;
  std::vector<GroupIntervals> participant_intervals;  ///< participant unit only
  std::vector<Json> measures;
};

/// The participant bootstrap of every grouping at once (the same draws for all groups).
void ParticipantIntervals(const LogCube& cube, const SharedLabels& labels,
                          const SummaryOptions& options, std::vector<Grouping>& groupings) {
  std::vector<std::vector<std::string>> columns;
  std::vector<const std::vector<Group>*> groups;
  std::vector<Grouping*> resampled;
  for (Grouping& g : groupings) {
    g.participant_intervals.resize(g.groups.size());
    if (std::find(g.columns.begin(), g.columns.end(), "participant") != g.columns.end()) {
      for (auto& i : g.participant_intervals) {
        i.reason =
            "one participant per group: no participant bootstrap (--bootstrap-unit trial "
            "resamples the group's trials)";
      }
      continue;
    }
    columns.push_back(g.columns);
    groups.push_back(&g.groups);
    resampled.push_back(&g);
  }
  if (resampled.empty()) return;
  const ClusteredCounts counts = ClusteredCountsOf(cube, labels, columns, groups);
  const ParticipantBootstrapResult result = ParticipantBootstrap(counts, options.bootstrap);
  std::size_t next = 0;
  for (Grouping* g : resampled) {
    for (auto& i : g->participant_intervals) {
      const std::size_t participants = result.participants_in_group[next];
      i.intervals = result.intervals[next++];
      if (participants < 2) {
        i.reason = participants == 0 ? "no trials"
                                     : "trials of a single participant: no participant "
                                       "bootstrap (--bootstrap-unit trial resamples them)";
      }
    }
  }
}

Json InputJson(const LogCube& cube) {
  Json snrs = Json::array();
  for (const auto& v : ValuesOf(cube, "snr_db")) snrs.push_back(ValueJson("snr_db", v));
  return {{"rows", cube.stats.rows},
          {"practice_excluded", cube.stats.practice_skipped},
          {"trials", cube.stats.trials},
          {"incongruent_trials", cube.stats.incongruent},
          {"participants", cube.trials.participants()},
          {"participant_sessions", cube.stats.participant_sessions},
          {"conditions", ValuesOf(cube, "condition")},
          {"snr_db", cube.KeyIndex("snr_db") >= 0 ? snrs : Json(nullptr)}};
}

Json GroupsJson(const Grouping& g) {
  Json groups = Json::array();
  for (std::size_t i = 0; i < g.groups.size(); ++i) {
    const Group& group = g.groups[i];
    Json values = Json::object();
    for (std::size_t c = 0; c < g.columns.size(); ++c) {
      values[g.columns[c]] = ValueJson(g.columns[c], group.values[c]);
    }
    groups.push_back(
        {{"by", values},
         {"measures", g.measures[i]},
         {"mean_rt_ms",
          group.rt_count > 0 ? Json(group.rt_mean_ms_sum / group.rt_count) : Json(nullptr)},
         {"confusion", ConfusionJson(group.matrix)}});
  }
  return groups;
}

Json SumbyPollackJson(const LogCube& cube, const SharedLabels& labels,
                      const SummaryOptions& options, const Grouping& by_condition,
                      const Grouping* by_condition_snr) {
  Json sp;
  sp["audio_only"] = options.audio_only;
  const auto& conditions = ValuesOf(cube, "condition");
  if (std::find(conditions.begin(), conditions.end(), options.audio_only) == conditions.end()) {
    sp["reason"] =
        "no trials in the audio-only condition '" + options.audio_only + "' (see --audio-only)";
    return sp;
  }
  sp["pooled"] = SumbyPollackRows(by_condition.groups, 0, options.audio_only, {"condition"});
  if (by_condition_snr != nullptr) {
    sp["by_snr"] =
        SumbyPollackRows(by_condition_snr->groups, 0, options.audio_only, {"condition", "snr_db"});
  }
  sp["by_participant"] =
      summary_detail::SumbyPollackByParticipant(cube, labels, options.audio_only);
  return sp;
}

/// summary.json's "options" of a log: what was asked, and the bootstrap unit used.
Json LogOptionsJson(const FeatureTable& inventory, const SummaryOptions& options,
                    BootstrapUnit unit) {
  Json json = {{"by", options.by},
               {"audio_only", options.audio_only},
               {"tree_method", LinkageName(options.tree_linkage)},
               {"cut_height", options.cut_height},
               {"bootstrap_replicates", options.bootstrap.replicates},
               {"bootstrap_seed", options.bootstrap.seed},
               {"bootstrap_unit", BootstrapUnitName(unit)},
               {"inventory", inventory.name()}};
  if (unit != options.bootstrap_unit) {
    json["bootstrap_unit_reason"] = "the log has a single participant: its trials are resampled";
  }
  return json;
}

/// "conditions": per condition, pooled over SNRs, its measures, confusion matrix and tree.
Json ConditionsJson(const Grouping& by_condition, const SummaryOptions& options) {
  Json conditions = Json::array();
  for (std::size_t i = 0; i < by_condition.groups.size(); ++i) {
    const Group& g = by_condition.groups[i];
    conditions.push_back({{"condition", g.values[0]},
                          {"measures", by_condition.measures[i]},
                          {"confusion", ConfusionJson(g.matrix)},
                          {"tree", TreeJson(g.matrix, options)}});
  }
  return conditions;
}

/// "by_condition_snr": per condition and SNR, the curves of figure 5.3 (5.7) and the trees of
/// figure 5.5 (5.8).
Json CurvesJson(const Grouping& by_condition_snr, const SummaryOptions& options) {
  Json curves = Json::array();
  for (std::size_t i = 0; i < by_condition_snr.groups.size(); ++i) {
    const Group& g = by_condition_snr.groups[i];
    curves.push_back({{"condition", g.values[0]},
                      {"snr_db", ValueJson("snr_db", g.values[1])},
                      {"measures", by_condition_snr.measures[i]},
                      {"tree", TreeJson(g.matrix, options)}});
  }
  return curves;
}

}  // namespace

bool ParticipantKeyNeeded(const SummaryOptions& options) {
  if (options.bootstrap_unit != BootstrapUnit::kParticipant) return false;
  const bool has_participant =
      std::find(options.by.begin(), options.by.end(), "participant") != options.by.end();
  return !has_participant && std::any_of(options.by.begin(), options.by.end(), [](const auto& c) {
    return std::find(kBuiltInKeyColumns.begin(), kBuiltInKeyColumns.end(), c) ==
           kBuiltInKeyColumns.end();
  });
}

std::vector<std::string> DefaultGrouping(const LogCube& cube) {
  std::vector<std::string> by = {"condition"};
  if (cube.KeyIndex("snr_db") >= 0) by.push_back("snr_db");
  return by;
}

Json SummarizeLog(const LogCube& cube, const FeatureTable& inventory,
                  const SummaryOptions& options) {
  options.Check();
  const bool has_snr = cube.KeyIndex("snr_db") >= 0;
  const BootstrapUnit unit =
      cube.trials.participants() >= 2 ? options.bootstrap_unit : BootstrapUnit::kTrial;
  Json out;
  out["kind"] = "response_log";
  out["source"] = cube.source;
  out["simulated"] = IsSimulated(cube);
  out["input"] = InputJson(cube);
  out["selection"] = SelectionJson(cube);
  out["options"] = LogOptionsJson(inventory, options, unit);

  // The groupings: --by, per condition (pooled), per condition and SNR; each computed once.
  std::vector<Grouping> groupings;
  const auto index_of = [&](const std::vector<std::string>& columns) {
    for (std::size_t i = 0; i < groupings.size(); ++i) {
      if (groupings[i].columns == columns) return i;
    }
    groupings.push_back(Grouping{columns, {}, {}, {}});
    return groupings.size() - 1;
  };
  const std::size_t by_index = index_of(options.by);
  const std::size_t condition_index = index_of({"condition"});
  const std::size_t condition_snr_index = has_snr ? index_of({"condition", "snr_db"}) : 0;
  for (Grouping& g : groupings) g.groups = GroupMatrices(cube, g.columns);
  const SharedLabels labels = SharedLabelsOf(cube);
  if (unit == BootstrapUnit::kParticipant) ParticipantIntervals(cube, labels, options, groupings);
  for (Grouping& g : groupings) {
    for (std::size_t i = 0; i < g.groups.size(); ++i) {
      g.measures.push_back(FullMeasures(
          g.groups[i].matrix, inventory, options,
          unit == BootstrapUnit::kParticipant ? &g.participant_intervals[i] : nullptr));
    }
  }
  const Grouping& by_condition = groupings[condition_index];
  const Grouping* by_condition_snr = has_snr ? &groupings[condition_snr_index] : nullptr;

  out["labels"] = {{"stimuli", labels.stimuli}, {"responses", labels.responses}};
  out["groups"] = GroupsJson(groupings[by_index]);
  out["conditions"] = ConditionsJson(by_condition, options);
  if (by_condition_snr != nullptr) out["by_condition_snr"] = CurvesJson(*by_condition_snr, options);
  const std::vector<ParticipantRate> rates = ParticipantRates(cube);
  out["participant_rates"] = summary_detail::ParticipantRatesJson(cube, rates);
  out["sumby_pollack"] = SumbyPollackJson(cube, labels, options, by_condition, by_condition_snr);
  out["anova"] = summary_detail::AnovaJson(cube, rates);
  out["mcnemar"] = summary_detail::McNemarSectionJson(cube);
  out["mcgurk"] = summary_detail::McGurkJson(cube);
  out["mcgurk_mcnemar"] = summary_detail::McGurkMcNemarJson(cube);
  return out;
}

Json SummarizeTables(const std::vector<std::pair<std::string, ConfusionMatrix>>& tables,
                     const FeatureTable& inventory, const SummaryOptions& options) {
  options.Check();
  Json out;
  out["kind"] = "count_tables";
  out["simulated"] = false;
  out["options"] = {{"audio_only", options.audio_only},
                    {"tree_method", LinkageName(options.tree_linkage)},
                    {"cut_height", options.cut_height},
                    {"bootstrap_replicates", options.bootstrap.replicates},
                    {"bootstrap_seed", options.bootstrap.seed},
                    {"bootstrap_unit", "trial"},
                    {"inventory", inventory.name()}};
  Json conditions = Json::array();
  const ConfusionMatrix* audio = nullptr;
  for (const auto& [name, m] : tables) {
    for (const auto& label : m.stimuli) {
      if (!inventory.Contains(label)) {
        throw core::InputError("table '" + name + "': stimulus label '" + label +
                               "' is not in the inventory " + inventory.name());
      }
    }
    for (const auto& label : m.responses) {
      if (!inventory.Contains(label)) {
        throw core::InputError("table '" + name + "': response label '" + label +
                               "' is not in the inventory " + inventory.name());
      }
    }
    if (name == options.audio_only) audio = &m;
    conditions.push_back({{"condition", name},
                          {"measures", FullMeasures(m, inventory, options, nullptr)},
                          {"confusion", ConfusionJson(m)},
                          {"tree", TreeJson(m, options)}});
  }
  out["conditions"] = conditions;
  Json sp;
  sp["audio_only"] = options.audio_only;
  if (audio == nullptr) {
    sp["reason"] = "no table named '" + options.audio_only + "' (see --audio-only)";
  } else {
    Json pooled = Json::array();
    const Measured t_a = ComputeMeasures(*audio).T;
    for (const auto& [name, m] : tables) {
      if (name == options.audio_only) continue;
      const Measured t_av = ComputeMeasures(m).T;
      const Measured r = SumbyPollack(t_av, t_a);
      Json j = {
          {"condition", name}, {"T_AV", Value(t_av)}, {"T_A", Value(t_a)}, {"R_vc", Value(r)}};
      if (!r.value) j["reason"] = r.reason;
      pooled.push_back(j);
    }
    sp["pooled"] = pooled;
  }
  out["sumby_pollack"] = sp;
  return out;
}

}  // namespace plavis::analysis
