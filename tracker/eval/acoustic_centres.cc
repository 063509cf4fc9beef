#include "tracker/eval/acoustic_centres.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/text.h"
#include "corpora/labels/sampa.h"

namespace plavis::tracker {

bool IsSilenceLabel(std::string_view label) {
  const std::string_view l = core::Trim(label);
  return l.empty() || l == "_" || l == "#" || l == "sil" || l == "sp" || l == "pau";
}

std::vector<PhoneSample> SampleAcousticCentres(const corpora::TextGrid& grid,
                                               std::string_view source,
                                               const Trajectory& trajectory,
                                               const AcousticCentreOptions& options) {
  const std::string where(source);
  const corpora::Tier* tier = grid.Find(options.tier);
  if (tier == nullptr || !tier->is_interval) {
    std::string names;
    for (const auto& t : grid.tiers) names += (names.empty() ? "'" : ", '") + t.name + "'";
    throw core::InputError(where + ": no interval tier '" + options.tier +
                           "' (tiers: " + (names.empty() ? "none" : names) + ")");
  }
  if (trajectory.frames.empty()) return {};
  const double t0 = trajectory.frames.front().time_s;
  const double t_last = trajectory.frames.back().time_s;
  constexpr double kCover = 1e-3;  // s
  // Outside the tier's extent nothing was recorded (a take films --lead of silence before its
  // WAV starts and after it ends): up to max_silent_margin_s of it on each side is accepted.
  const double before = tier->xmin - t0, after = t_last - tier->xmax;
  if (before > options.max_silent_margin_s + kCover ||
      after > options.max_silent_margin_s + kCover) {
    throw core::InputError(core::Format(
        "%s: the labels of tier '%s' cover %.3f-%.3f s, but the video runs from %.3f to %.3f s "
        "(at most %g s of the video may lie outside the labels on each side)",
        where.c_str(), options.tier.c_str(), tier->xmin, tier->xmax, t0, t_last,
        options.max_silent_margin_s));
  }
  const int n = static_cast<int>(trajectory.frames.size());
  const double fps = n > 1 ? trajectory.FrameRate() : 0;
  std::vector<PhoneSample> samples;
  for (std::size_t i = 0; i < tier->intervals.size(); ++i) {
    const corpora::Interval& interval = tier->intervals[i];
    if (IsSilenceLabel(interval.text)) continue;
    const std::string phone(core::Trim(interval.text));
    if (!corpora::IsSampaPhoneme(phone)) {
      throw core::InputError(core::Format(
          "%s: tier '%s', interval %zu (%.3f-%.3f s): '%s' is not a French SAMPA phoneme",
          where.c_str(), options.tier.c_str(), i + 1, interval.xmin, interval.xmax, phone.c_str()));
    }
    PhoneSample s;
    s.phone = phone;
    s.vowel = corpora::IsSampaVowel(phone);
    s.start_s = interval.xmin;
    s.end_s = interval.xmax;
    s.centre_s = 0.5 * (interval.xmin + interval.xmax);
    const double position = n > 1 ? (s.centre_s - t0) * fps : 0;
    if (position < -0.5 || position > (n - 1) + 0.5) continue;
    s.frame = std::clamp(static_cast<int>(std::floor(position + 0.5)), 0, n - 1);
    samples.push_back(s);
  }
  return samples;
}

}  // namespace plavis::tracker
