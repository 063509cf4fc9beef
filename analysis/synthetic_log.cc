#include "analysis/synthetic_log.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "analysis/response_log.h"
#include "core/error.h"
#include "core/error_context.h"
#include "core/random.h"
#include "core/text.h"

namespace plavis::analysis {

SyntheticExperiment SyntheticExperimentDesign(int experiment, const SyntheticLogOptions& options) {
  SyntheticExperiment design;
  design.options = options;
  if (experiment == 1) {
    design.conditions = {"nil", "natural", "plf"};
    design.error_tables = design.conditions;
  } else if (experiment == 2) {
    design.conditions = {"ground_truth", "tex_lin", "tex_cst", "la_lin"};
    design.error_tables.assign(design.conditions.size(), "plf");
    design.options.snrs_db = {-24, -18, 0};
    design.options.mixed_session = true;
  } else {
    throw core::InputError("--experiment: expected 1 or 2, got " + std::to_string(experiment));
  }
  return design;
}

void SyntheticLogOptions::Check() const {
  if (participants < 1)
    throw core::InputError("participants: expected at least 1, got " +
                           std::to_string(participants));
  if (vowels.empty() || snrs_db.empty())
    throw core::InputError("vowels and snrs_db must not be empty");
  if (repeats < 1)
    throw core::InputError("repeats: expected at least 1, got " + std::to_string(repeats));
  if (practice_trials < 0) throw core::InputError("practice_trials: expected >= 0");
}

namespace {

/// Weight of the (incongruent) video in a McGurk trial: the share of answers it draws away
/// from the audio consonant.
double VisualWeight(const std::string& condition) {
  if (condition == "nil") return 0;
  if (condition == "natural") return 0.8;
  return 0.4;
}

double SnrMidpoint(const std::string& condition) {
  if (condition == "nil") return -6;
  if (condition == "natural") return -30;
  return -21;
}

struct Stimulus {
  std::string condition, vowel, audio, video;
  double snr_db;
};

/// One session's trials in a random order: every stimulus of each of its conditions (the
/// design's 3 vowels × consonants × SNRs, and one McGurk stimulus per SNR).
std::vector<Stimulus> SessionTrials(const std::vector<std::string>& conditions,
                                    const std::map<std::string, ConfusionMatrix>& patterns,
                                    const SyntheticLogOptions& options, core::Rng& rng) {
  std::vector<Stimulus> list;
  for (const auto& condition : conditions) {
    const auto it = patterns.find(condition);
    if (it == patterns.end()) {
      throw core::InputError("simulate-log: no confusion pattern for condition '" + condition +
                             "'");
    }
    for (const auto& vowel : options.vowels) {
      for (const auto& c : it->second.stimuli) {
        for (const double snr : options.snrs_db) list.push_back({condition, vowel, c, c, snr});
      }
    }
    for (const double snr : options.snrs_db) list.push_back({condition, "a", "b", "g", snr});
  }
  // Fisher-Yates with the project's uniform index.
  for (std::size_t i = list.size(); i > 1; --i) {
    std::swap(list[i - 1], list[core::UniformIndex(rng, i)]);
  }
  return list;
}

/// The model's answer to one trial (see the header).
std::string Answer(const Stimulus& s, const ConfusionMatrix& pattern, double offset,
                   core::Rng& rng) {
  constexpr double kGuess = 0.1, kLapse = 0.03, kWidthDb = 6;
  const bool mcgurk = s.audio != s.video;
  // A McGurk trial is heard as its audio alone would be (the nil curve), then the video draws a
  // share of the answers away from the audio consonant.
  const double z = (s.snr_db - SnrMidpoint(mcgurk ? "nil" : s.condition)) / kWidthDb + offset;
  double p_correct = kGuess + (1 - kGuess - kLapse) / (1 + std::exp(-z));
  if (mcgurk) p_correct *= 1 - VisualWeight(s.condition);
  if (core::UniformUnit(rng) < p_correct) return s.audio;
  if (mcgurk) return core::UniformUnit(rng) < 0.6 ? "d" : "g";
  const int row = pattern.StimulusIndex(s.audio);
  double off = 0;
  for (Eigen::Index j = 0; j < pattern.counts.cols(); ++j) {
    if (pattern.responses[j] != s.audio) off += pattern.counts(row, j);
  }
  double u = core::UniformUnit(rng) * off;
  for (Eigen::Index j = 0; j < pattern.counts.cols(); ++j) {
    if (pattern.responses[j] == s.audio) continue;
    u -= pattern.counts(row, j);
    if (u < 0) return pattern.responses[j];
  }
  return pattern.responses[0] == s.audio ? pattern.responses[1] : pattern.responses[0];
}

}  // namespace

std::int64_t WriteSyntheticLog(std::ostream& out, const std::vector<std::string>& condition_order,
                               const std::map<std::string, ConfusionMatrix>& error_patterns,
                               const SyntheticLogOptions& options) {
  core::WithContext("simulate-log: ", [&] { options.Check(); });
  core::Rng rng(options.seed);

  for (std::size_t i = 0; i < kLogColumns.size(); ++i) out << (i ? "\t" : "") << kLogColumns[i];
  out << "\n";
  // Sessions: one per condition (experiment I), or one mixing them all (experiment II).
  std::vector<std::vector<std::string>> sessions;
  if (options.mixed_session) {
    sessions.push_back(condition_order);
  } else {
    for (const auto& c : condition_order) sessions.push_back({c});
  }
  std::int64_t rows = 0;
  char buffer[512];
  for (int p = 0; p < options.participants; ++p) {
    const std::string participant = core::Format("sim-P%02d", p + 1);
    const double offset = 0.5 * core::Gaussian(rng);
    int session_number = 0;
    for (int repeat = 0; repeat < options.repeats; ++repeat) {
      for (const auto& conditions : sessions) {
        ++session_number;
        const std::vector<Stimulus> list = SessionTrials(conditions, error_patterns, options, rng);
        const int practice = options.practice_trials;
        const int total = practice + static_cast<int>(list.size());
        for (int t = 0; t < total; ++t) {
          const Stimulus& s = t < practice ? list[list.size() - 1 - t] : list[t - practice];
          const std::string response = Answer(s, error_patterns.at(s.condition), offset, rng);
          const double rt = 600 + 900 * core::UniformUnit(rng) + 20 * std::max(0.0, -s.snr_db);
          const std::string stimulus_id = s.vowel + s.audio + s.vowel + "_" + s.vowel + s.video +
                                          s.vowel + core::Format("_%+gdB", s.snr_db);
          const int n = std::snprintf(
              buffer, sizeof(buffer),
              "%s\t%d\t1\t%d\t%s\t%s\t%s\t%s\t%s\t%g\t%s\t%d\t%.0f\t%d\t\t\n", participant.c_str(),
              session_number, t + 1, s.condition.c_str(), stimulus_id.c_str(), s.vowel.c_str(),
              s.audio.c_str(), s.video.c_str(), s.snr_db, response.c_str(),
              response == s.audio ? 1 : 0, rt, t < practice ? 1 : 0);
          out.write(buffer, n);
          ++rows;
        }
      }
    }
  }
  return rows;
}

}  // namespace plavis::analysis
