#include "analysis/summary.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "analysis/stat_tests.h"
#include "core/error.h"
#include "core/text.h"

namespace plavis::analysis {

using core::Json;

bool SummaryOptions::Check(std::string* error) const {
  if (!(cut_height >= 0 && cut_height <= 1)) {
    if (error)
      *error =
          "--cut: expected a dissimilarity between 0 and 1, got " + core::FormatNumber(cut_height);
    return false;
  }
  return bootstrap.Check(error);
}

namespace {

Json Value(const Measured& m) { return m.value ? Json(*m.value) : Json(nullptr); }

void PutMeasured(Json& out, Json& reasons, const char* key, const Measured& m) {
  out[key] = Value(m);
  if (!m.value) reasons[key] = m.reason;
}

Json IntervalJson(const Interval& i) {
  if (!i.low) return nullptr;
  return Json::array({*i.low, *i.high});
}

/// Measures + bootstrap intervals + per-feature T of one matrix.
Json FullMeasures(const ConfusionMatrix& m, const FeatureTable& inventory,
                  const SummaryOptions& options) {
  const MatrixMeasures measures = ComputeMeasures(m);
  Json j = MeasuresToJson(measures);
  j.erase("labels");
  if (measures.n > 0) {
    const BootstrapIntervals b = Bootstrap(m, options.bootstrap);
    j["ci95_identification_rate"] = IntervalJson(b.identification_rate);
    j["ci95_T"] = IntervalJson(b.T);
  } else {
    j["ci95_identification_rate"] = nullptr;
    j["ci95_T"] = nullptr;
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
  const auto& participants = cube.tallies.participants;
  return !participants.empty() &&
         std::all_of(participants.begin(), participants.end(),
                     [](const std::string& p) { return p.rfind("sim-", 0) == 0; });
}

const std::vector<std::string>& ValuesOf(const LogCube& cube, const std::string& column) {
  static const std::vector<std::string> kNone = {""};
  const int k = cube.KeyIndex(column);
  return k < 0 ? kNone : cube.key_values[k];
}

Json AnovaJson(const LogCube& cube) {
  const bool has_snr = cube.KeyIndex("snr_db") >= 0;
  const auto& participants = cube.tallies.participants;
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
  for (std::uint32_t p = 0; p < participants.size(); ++p) {
    std::vector<double> row;
    for (std::uint32_t c = 0; c < conditions.size(); ++c) {
      for (std::uint32_t s = 0; s < snrs.size(); ++s) {
        const auto it = cube.tallies.rates.find({p, c, s});
        if (it == cube.tallies.rates.end() || it->second[0] == 0) {
          out["result"] = nullptr;
          out["reason"] = "participant '" + participants[p] + "' has no trials in condition '" +
                          conditions[c] + (has_snr ? "' at " + snrs[s] + " dB" : "'") +
                          ": the repeated-measures ANOVA needs every cell";
          return out;
        }
        row.push_back(100.0 * it->second[1] / it->second[0]);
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

  // Paired t-tests between conditions at each SNR, Holm-adjusted within each SNR (5.4.2.1).
  Json pairwise = Json::array();
  for (std::size_t s = 0; s < snrs.size(); ++s) {
    std::vector<Json> tests;
    std::vector<double> ps;
    for (std::size_t a = 0; a < conditions.size(); ++a) {
      for (std::size_t b = a + 1; b < conditions.size(); ++b) {
        std::vector<double> x, y;
        for (std::size_t p = 0; p < participants.size(); ++p) {
          x.push_back(data.values[p][a * snrs.size() + s]);
          y.push_back(data.values[p][b * snrs.size() + s]);
        }
        Json j = {{"snr_db", snrs[s]}, {"a", conditions[a]}, {"b", conditions[b]}};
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
  out["pairwise"] = pairwise;
  return out;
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
        j[i == condition_position ? std::string("condition") : other_keys[i]] = av.values[i];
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

/// R_vc per participant from the per-participant tallies (labels of the pooled matrices).
Json SumbyPollackByParticipant(const LogCube& cube, const std::vector<Group>& by_condition,
                               const std::string& audio_only) {
  Json rows = Json::array();
  if (by_condition.empty()) return rows;
  const auto& conditions = ValuesOf(cube, "condition");
  const std::uint32_t a = static_cast<std::uint32_t>(
      std::find(conditions.begin(), conditions.end(), audio_only) - conditions.begin());
  const ConfusionMatrix& shape = by_condition[0].matrix;
  const std::size_t n_labels = cube.labels.size();
  const auto matrix_of = [&](std::uint32_t p, std::uint32_t c) {
    ConfusionMatrix m = ConfusionMatrix::Zero(shape.stimuli, shape.responses);
    const auto it = cube.tallies.matrices.find({p, c});
    if (it == cube.tallies.matrices.end()) return m;
    for (std::size_t i = 0; i < shape.stimuli.size(); ++i) {
      const std::size_t si =
          std::find(cube.labels.begin(), cube.labels.end(), shape.stimuli[i]) - cube.labels.begin();
      for (std::size_t j = 0; j < shape.responses.size(); ++j) {
        const std::size_t rj =
            std::find(cube.labels.begin(), cube.labels.end(), shape.responses[j]) -
            cube.labels.begin();
        m.counts(i, j) = it->second[si * n_labels + rj];
      }
    }
    return m;
  };
  for (std::uint32_t p = 0; p < cube.tallies.participants.size(); ++p) {
    const Measured t_a = ComputeMeasures(matrix_of(p, a)).T;
    for (std::uint32_t c = 0; c < conditions.size(); ++c) {
      if (c == a) continue;
      const Measured t_av = ComputeMeasures(matrix_of(p, c)).T;
      const Measured r = SumbyPollack(t_av, t_a);
      Json j = {{"participant", cube.tallies.participants[p]},
                {"condition", conditions[c]},
                {"T_AV", Value(t_av)},
                {"T_A", Value(t_a)},
                {"R_vc", Value(r)}};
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

Json SummarizeLog(const LogCube& cube, const FeatureTable& inventory,
                  const SummaryOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw core::InputError(error);
  Json out;
  out["kind"] = "response_log";
  out["source"] = cube.source;
  out["simulated"] = IsSimulated(cube);
  out["input"] = {
      {"rows", cube.stats.rows},
      {"practice_excluded", cube.stats.practice_skipped},
      {"trials", cube.stats.trials},
      {"incongruent_trials", cube.stats.incongruent},
      {"participants", cube.tallies.participants.size()},
      {"participant_sessions", cube.stats.participant_sessions},
      {"conditions", ValuesOf(cube, "condition")},
      {"snr_db", cube.KeyIndex("snr_db") >= 0 ? Json(ValuesOf(cube, "snr_db")) : Json(nullptr)}};
  out["options"] = {
      {"by", options.by},
      {"stimulus", options.group.stimulus == StimulusSide::kAudio ? "audio" : "video"},
      {"include_incongruent", options.group.include_incongruent},
      {"audio_only", options.audio_only},
      {"tree_method", LinkageName(options.tree_linkage)},
      {"cut_height", options.cut_height},
      {"bootstrap_replicates", options.bootstrap.replicates},
      {"bootstrap_seed", options.bootstrap.seed},
      {"inventory", inventory.name()}};

  // Measures (with their bootstrap) are computed once per group even when two sections show
  // the same grouping (the default --by is condition × SNR, as the curves).
  std::map<std::string, Json> measures_cache;
  const auto measures_of = [&](const std::vector<std::string>& columns, const Group& g) {
    std::string key;
    for (const auto& c : columns) key += c + "\x1f";
    for (const auto& v : g.values) key += "\x1e" + v;
    auto it = measures_cache.find(key);
    if (it == measures_cache.end())
      it = measures_cache.emplace(key, FullMeasures(g.matrix, inventory, options)).first;
    return it->second;
  };

  // User grouping.
  const std::vector<Group> by_groups = GroupMatrices(cube, options.by, options.group);
  if (!by_groups.empty()) {
    out["labels"] = {{"stimuli", by_groups[0].matrix.stimuli},
                     {"responses", by_groups[0].matrix.responses}};
  }
  Json groups = Json::array();
  for (const Group& g : by_groups) {
    Json j;
    Json values = Json::object();
    for (std::size_t i = 0; i < options.by.size(); ++i) values[options.by[i]] = g.values[i];
    j["by"] = values;
    j["measures"] = measures_of(options.by, g);
    j["mean_rt_ms"] = g.rt_count > 0 ? Json(g.rt_mean_ms_sum / g.rt_count) : Json(nullptr);
    j["confusion"] = ConfusionJson(g.matrix);
    groups.push_back(j);
  }
  out["groups"] = groups;

  // Per condition, pooled: measures, features, trees.
  Json conditions = Json::array();
  const std::vector<Group> by_condition = GroupMatrices(cube, {"condition"}, options.group);
  for (const Group& g : by_condition) {
    conditions.push_back({{"condition", g.values[0]},
                          {"measures", measures_of({"condition"}, g)},
                          {"confusion", ConfusionJson(g.matrix)},
                          {"tree", TreeJson(g.matrix, options)}});
  }
  out["conditions"] = conditions;

  // Per condition and SNR: the curves of figure 5.3 and the trees of figure 5.5.
  const bool has_snr = cube.KeyIndex("snr_db") >= 0;
  if (has_snr) {
    Json curves = Json::array();
    for (const Group& g : GroupMatrices(cube, {"condition", "snr_db"}, options.group)) {
      curves.push_back({{"condition", g.values[0]},
                        {"snr_db", *core::ParseDouble(g.values[1])},
                        {"measures", measures_of({"condition", "snr_db"}, g)},
                        {"tree", TreeJson(g.matrix, options)}});
    }
    out["by_condition_snr"] = curves;
  }

  // Sumby-Pollack (eq. 5.9): pooled, per SNR, per participant.
  Json sp;
  sp["audio_only"] = options.audio_only;
  const auto& condition_values = ValuesOf(cube, "condition");
  if (std::find(condition_values.begin(), condition_values.end(), options.audio_only) ==
      condition_values.end()) {
    sp["reason"] =
        "no trials in the audio-only condition '" + options.audio_only + "' (see --audio-only)";
  } else {
    sp["pooled"] = SumbyPollackRows(by_condition, 0, options.audio_only, {"condition"});
    if (has_snr) {
      sp["by_snr"] = SumbyPollackRows(GroupMatrices(cube, {"condition", "snr_db"}, options.group),
                                      0, options.audio_only, {"condition", "snr_db"});
    }
    sp["by_participant"] = SumbyPollackByParticipant(cube, by_condition, options.audio_only);
  }
  out["sumby_pollack"] = sp;

  out["anova"] = AnovaJson(cube);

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
                      {"snr_db", row.snr_db},
                      {"n", row.n},
                      {"audio_answers_percent",
                       row.n > 0 ? Json(100 * row.audio_answers / row.n) : Json(nullptr)},
                      {"video_answers_percent",
                       row.n > 0 ? Json(100 * row.video_answers / row.n) : Json(nullptr)},
                      {"responses", distribution}});
  }
  out["mcgurk"] = mcgurk;
  return out;
}

Json SummarizeTables(const std::vector<std::pair<std::string, ConfusionMatrix>>& tables,
                     const FeatureTable& inventory, const SummaryOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw core::InputError(error);
  Json out;
  out["kind"] = "count_tables";
  out["simulated"] = false;
  out["options"] = {{"audio_only", options.audio_only},
                    {"tree_method", LinkageName(options.tree_linkage)},
                    {"cut_height", options.cut_height},
                    {"bootstrap_replicates", options.bootstrap.replicates},
                    {"bootstrap_seed", options.bootstrap.seed},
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
                          {"measures", FullMeasures(m, inventory, options)},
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
