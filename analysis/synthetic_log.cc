#include "analysis/synthetic_log.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "analysis/response_log.h"
#include "core/error.h"
#include "core/random.h"
#include "core/text.h"

namespace plavis::analysis {

bool SyntheticLogOptions::Check(std::string* error) const {
  if (participants < 1) {
    if (error) *error = "participants: expected at least 1, got " + std::to_string(participants);
    return false;
  }
  if (vowels.empty() || snrs_db.empty()) {
    if (error) *error = "vowels and snrs_db must not be empty";
    return false;
  }
  if (repeats < 1) {
    if (error) *error = "repeats: expected at least 1, got " + std::to_string(repeats);
    return false;
  }
  if (practice_trials < 0) {
    if (error) *error = "practice_trials: expected >= 0";
    return false;
  }
  return true;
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
  std::string vowel, audio, video;
  double snr_db;
};

}  // namespace

std::int64_t WriteSyntheticLog(std::ostream& out, const std::vector<std::string>& condition_order,
                               const std::map<std::string, ConfusionMatrix>& error_patterns,
                               const SyntheticLogOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw core::InputError("simulate-log: " + error);
  constexpr double kGuess = 0.1, kLapse = 0.03, kWidthDb = 6;
  core::Rng rng(options.seed);

  for (std::size_t i = 0; i < kLogColumns.size(); ++i) out << (i ? "\t" : "") << kLogColumns[i];
  out << "\n";
  std::int64_t rows = 0;
  char buffer[512];
  for (int p = 0; p < options.participants; ++p) {
    const std::string participant = core::Format("sim-P%02d", p + 1);
    const double offset = 0.5 * core::Gaussian(rng);
    int session_number = 0;
    for (int repeat = 0; repeat < options.repeats; ++repeat)
      for (const auto& condition : condition_order) {
        const auto it = error_patterns.find(condition);
        if (it == error_patterns.end()) {
          throw core::InputError("simulate-log: no confusion pattern for condition '" + condition +
                                 "'");
        }
        const ConfusionMatrix& pattern = it->second;
        ++session_number;
        std::vector<Stimulus> list;
        for (const auto& vowel : options.vowels) {
          for (const auto& c : pattern.stimuli) {
            for (const double snr : options.snrs_db) list.push_back({vowel, c, c, snr});
          }
        }
        for (const double snr : options.snrs_db) list.push_back({"a", "b", "g", snr});  // McGurk
        // Fisher-Yates with the project's uniform index.
        for (std::size_t i = list.size(); i > 1; --i) {
          std::swap(list[i - 1], list[core::UniformIndex(rng, i)]);
        }
        const int practice = options.practice_trials;
        const int total = practice + static_cast<int>(list.size());
        for (int t = 0; t < total; ++t) {
          const Stimulus& s = t < practice ? list[list.size() - 1 - t] : list[t - practice];
          const bool mcgurk = s.audio != s.video;
          // A McGurk trial is heard as its audio alone would be (the nil curve), then the video
          // draws a share of the answers away from the audio consonant.
          const double z = (s.snr_db - SnrMidpoint(mcgurk ? "nil" : condition)) / kWidthDb + offset;
          double p_correct = kGuess + (1 - kGuess - kLapse) / (1 + std::exp(-z));
          if (mcgurk) p_correct *= 1 - VisualWeight(condition);
          std::string response;
          if (core::UniformUnit(rng) < p_correct) {
            response = s.audio;
          } else if (mcgurk) {
            response = core::UniformUnit(rng) < 0.6 ? "d" : "g";
          } else {
            const int row = pattern.StimulusIndex(s.audio);
            double off = 0;
            for (Eigen::Index j = 0; j < pattern.counts.cols(); ++j) {
              if (pattern.responses[j] != s.audio) off += pattern.counts(row, j);
            }
            double u = core::UniformUnit(rng) * off;
            response =
                pattern.responses[0] == s.audio ? pattern.responses[1] : pattern.responses[0];
            for (Eigen::Index j = 0; j < pattern.counts.cols(); ++j) {
              if (pattern.responses[j] == s.audio) continue;
              u -= pattern.counts(row, j);
              if (u < 0) {
                response = pattern.responses[j];
                break;
              }
            }
          }
          const double rt = 600 + 900 * core::UniformUnit(rng) + 20 * std::max(0.0, -s.snr_db);
          const std::string stimulus_id = s.vowel + s.audio + s.vowel + "_" + s.vowel + s.video +
                                          s.vowel + core::Format("_%+gdB", s.snr_db);
          const int n = std::snprintf(
              buffer, sizeof(buffer),
              "%s\t%d\t1\t%d\t%s\t%s\t%s\t%s\t%s\t%g\t%s\t%d\t%.0f\t%d\t\t\n", participant.c_str(),
              session_number, t + 1, condition.c_str(), stimulus_id.c_str(), s.vowel.c_str(),
              s.audio.c_str(), s.video.c_str(), s.snr_db, response.c_str(),
              response == s.audio ? 1 : 0, rt, t < practice ? 1 : 0);
          out.write(buffer, n);
          ++rows;
        }
      }
  }
  return rows;
}

}  // namespace plavis::analysis
