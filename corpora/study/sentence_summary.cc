#include "corpora/study/sentence_summary.h"

#include <algorithm>
#include <cmath>

#include "analysis/plot.h"
#include "core/error.h"
#include "corpora/study/study_paths.h"
#include "tracker/eval/evaluation.h"
#include "tracker/eval/lip_descriptors.h"

namespace plavis::study {
using Json = core::Json;

namespace {

const Json& At(const Json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key))
    throw core::InputError("evaluation: no '" + key + "' in " + where);
  return j[key];
}

std::vector<double> Numbers(const Json& array) {
  std::vector<double> v;
  for (const Json& x : array) v.push_back(x.is_number() ? x.get<double>() : std::nan(""));
  return v;
}

/// Values and statistics of one pooled sample.
struct Pool {
  std::vector<double> rms;
  std::array<std::vector<double>, 4> lip;  // signed errors
  /// `with_values`: also the errors themselves (rms, and |lip error| per descriptor), for the
  /// study's box plots.
  Json Summary(bool with_values, bool with_lip_values = false) const {
    Json j;
    j["samples"] = rms.size();
    j["rms_mm"] = tracker::SummaryStats(rms);
    Json median = Json::object(), root_mean = Json::object();
    for (int d = 0; d < 4; ++d) {
      std::vector<double> a;
      double ss = 0;
      for (double e : lip[d]) {
        a.push_back(std::abs(e));
        ss += e * e;
      }
      const char* key = tracker::kLipDescriptorKeys[d];
      median[key] = a.empty() ? Json(nullptr) : tracker::SummaryStats(a)["median"];
      root_mean[key] = a.empty() ? Json(nullptr) : Json(std::sqrt(ss / a.size()));
    }
    if (!lip[0].empty()) {
      j["lip_mm"] = median;
      j["lip_rms_mm"] = root_mean;
    }
    if (with_values) {
      j["values"] = rms;
      if (with_lip_values && !lip[0].empty()) {
        Json abs = Json::object();
        for (int d = 0; d < 4; ++d) {
          std::vector<double> a;
          for (double e : lip[d]) a.push_back(std::abs(e));
          abs[tracker::kLipDescriptorKeys[d]] = a;
        }
        j["lip_abs_values"] = abs;
      }
    }
    return j;
  }
  void Add(const std::vector<double>& r, const std::array<std::vector<double>, 4>* e, int k) {
    rms.push_back(r[static_cast<std::size_t>(k)]);
    if (e)
      for (int d = 0; d < 4; ++d) lip[d].push_back((*e)[d][static_cast<std::size_t>(k)]);
  }
};

double Median(std::vector<double> v) {
  return v.empty() ? std::nan("") : tracker::SummaryStats(std::move(v))["median"].get<double>();
}

Json EvalsJson(std::vector<double> evals) {
  if (evals.empty()) return nullptr;
  std::sort(evals.begin(), evals.end());
  double sum = 0;
  for (double e : evals) sum += e;
  return {{"mean", sum / evals.size()},
          {"median", analysis::plot::Quantile(evals, 0.5)},
          {"p95", analysis::plot::Quantile(evals, 0.95)}};
}

/// One row of the per-sentence table.
Json SentenceRow(const SentenceRun& run, const SentenceSeries& s,
                 const std::vector<std::string>& kinds, const std::filesystem::path& root) {
  Json tracks = Json::object();
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    std::vector<double> centres;
    for (int f : s.centre_frames) centres.push_back(s.rms[k][static_cast<std::size_t>(f)]);
    const TrackRun& t = run.tracks[k];
    tracks[kinds[k]] = {{"rms_median_mm", Median(s.rms[k])},
                        {"centres_rms_median_mm", Median(centres)},
                        {"seconds", t.seconds},
                        {"frames_per_second", t.seconds > 0 ? t.frames / t.seconds : 0.0}};
  }
  return {{"id", run.id},
          {"text", run.text},
          {"folder", RelativeTo(run.folder, root)},
          {"evaluation", RelativeTo(run.folder / "eval" / "evaluation.html", root)},
          {"frames", run.frames},
          {"duration_s", run.duration_s},
          {"record_seconds", run.record_seconds},
          {"neutral_rms_median_mm", Median(s.neutral_rms)},
          {"tracks", tracks}};
}

}  // namespace

SentenceSeries ReadSentenceSeries(const Json& e, const std::vector<std::string>& kinds) {
  SentenceSeries s;
  const Json& labels = At(e, "labels", "the document");
  for (const Json& p : At(labels, "phones", "labels")) {
    s.centre_frames.push_back(At(p, "frame", "labels.phones").get<int>());
    s.centre_vowel.push_back(At(p, "vowel", "labels.phones").get<bool>());
  }
  s.neutral_rms = Numbers(At(At(At(e, "neutral", "the document"), "per_frame", "neutral"), "rms_mm",
                             "neutral.per_frame"));
  const Json& modelling = At(e, "modelling", "the document");
  if (!modelling.is_null()) s.modelling = Numbers(At(modelling, "values", "modelling"));
  const Json& truth = At(At(e, "truth", "the document"), "per_frame", "truth");
  const Json& tracks = At(e, "tracks", "the document");
  for (const std::string& kind : kinds) {
    const Json& pf = At(At(tracks, kind, "tracks"), "per_frame", "tracks." + kind);
    s.rms.push_back(Numbers(At(pf, "rms_mm", "tracks." + kind + ".per_frame")));
    std::array<std::vector<double>, 4> err;
    for (int d = 0; d < 4; ++d) {
      const char* key = tracker::kLipDescriptorKeys[d];
      const std::vector<double> a = Numbers(At(pf, key, "tracks." + kind + ".per_frame"));
      const std::vector<double> b = Numbers(At(truth, key, "truth.per_frame"));
      if (a.size() != b.size() || a.size() != s.rms.back().size())
        throw core::InputError("evaluation: tracks." + kind +
                               ": per-frame series of other lengths");
      for (std::size_t f = 0; f < a.size(); ++f) err[d].push_back(a[f] - b[f]);
    }
    s.lip_error.push_back(std::move(err));
  }
  for (int f : s.centre_frames)
    if (f < 0 || static_cast<std::size_t>(f) >= s.neutral_rms.size())
      throw core::InputError("evaluation: labels.phones: frame " + std::to_string(f) +
                             " outside the take");
  return s;
}

Json SummariseSentences(const std::vector<SentenceRun>& runs, const std::vector<std::string>& kinds,
                        const std::filesystem::path& root) {
  std::vector<Pool> frames(kinds.size()), centres(kinds.size()), vowels(kinds.size()),
      consonants(kinds.size());
  Pool neutral_frames, neutral_centres;
  std::vector<double> modelling;
  std::vector<std::vector<double>> evals(kinds.size());
  std::vector<double> seconds(kinds.size(), 0);
  std::vector<int> track_frames(kinds.size(), 0), at_budget(kinds.size(), 0);
  Json rows = Json::array();
  int total_frames = 0, vowel_count = 0;
  for (const SentenceRun& run : runs) {
    const SentenceSeries s = ReadSentenceSeries(run.evaluation, kinds);
    rows.push_back(SentenceRow(run, s, kinds, root));
    total_frames += static_cast<int>(s.neutral_rms.size());
    modelling.insert(modelling.end(), s.modelling.begin(), s.modelling.end());
    for (std::size_t f = 0; f < s.neutral_rms.size(); ++f)
      neutral_frames.Add(s.neutral_rms, nullptr, static_cast<int>(f));
    for (std::size_t c = 0; c < s.centre_frames.size(); ++c) {
      neutral_centres.Add(s.neutral_rms, nullptr, s.centre_frames[c]);
      vowel_count += s.centre_vowel[c];
    }
    for (std::size_t k = 0; k < kinds.size(); ++k) {
      for (std::size_t f = 0; f < s.rms[k].size(); ++f)
        frames[k].Add(s.rms[k], &s.lip_error[k], static_cast<int>(f));
      for (std::size_t c = 0; c < s.centre_frames.size(); ++c) {
        centres[k].Add(s.rms[k], &s.lip_error[k], s.centre_frames[c]);
        (s.centre_vowel[c] ? vowels : consonants)[k].Add(s.rms[k], &s.lip_error[k],
                                                         s.centre_frames[c]);
      }
      const TrackRun& t = run.tracks[k];
      evals[k].insert(evals[k].end(), t.evaluations.begin(), t.evaluations.end());
      seconds[k] += t.seconds;
      track_frames[k] += t.frames;
      at_budget[k] += t.frames_at_budget;
    }
  }
  Json tracks = Json::object();
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    Json c = centres[k].Summary(true, true);
    c["vowels"] = {{"samples", vowels[k].rms.size()},
                   {"rms_mm", tracker::SummaryStats(vowels[k].rms)}};
    c["consonants"] = {{"samples", consonants[k].rms.size()},
                       {"rms_mm", tracker::SummaryStats(consonants[k].rms)}};
    const auto lost = std::count_if(frames[k].rms.begin(), frames[k].rms.end(),
                                    [](double x) { return !(x <= kLostTrackMm); });
    tracks[kinds[k]] = {{"frames", frames[k].Summary(true)},
                        {"centres", c},
                        {"frames_above_3mm", lost},
                        {"evals_per_frame", EvalsJson(evals[k])},
                        {"frames_per_second", seconds[k] > 0 ? track_frames[k] / seconds[k] : 0.0},
                        {"seconds", seconds[k]},
                        {"frames_at_budget", at_budget[k]}};
  }
  return {{"sentences", rows},
          {"frames", total_frames},
          {"centres",
           {{"samples", neutral_centres.rms.size()},
            {"vowels", vowel_count},
            {"consonants", static_cast<int>(neutral_centres.rms.size()) - vowel_count}}},
          {"neutral",
           {{"frames", neutral_frames.Summary(true)}, {"centres", neutral_centres.Summary(true)}}},
          {"modelling", {{"rms_mm", tracker::SummaryStats(modelling)}, {"values", modelling}}},
          {"tracks", tracks}};
}

}  // namespace plavis::study
