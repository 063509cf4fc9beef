#include "stimuli/audio/activity.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/text.h"

namespace plavis::stimuli {
namespace {

bool EqualsIgnoringCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto lower = [](char c) { return (c >= 'A' && c <= 'Z') ? char(c - 'A' + 'a') : c; };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

// Appends [begin, end) to `segments`, merging with the last one when they touch or overlap.
void AppendMerged(std::vector<Segment>& segments, std::int64_t begin, std::int64_t end) {
  if (end <= begin) return;
  if (!segments.empty() && begin <= segments.back().end) {
    segments.back().end = std::max(segments.back().end, end);
  } else {
    segments.push_back({begin, end});
  }
}

}  // namespace

bool IsSilenceLabel(std::string_view text) {
  text = core::Trim(text);
  return text.empty() || text == "_" || text == "#" || text == "<p:>" ||
         EqualsIgnoringCase(text, "sil") || EqualsIgnoringCase(text, "sp");
}

std::vector<Segment> ActiveFromLabels(const corpora::Tier& tier, int sample_rate,
                                      std::int64_t total_samples) {
  if (!tier.is_interval) {
    throw core::InputError("tier '" + tier.name +
                           "' is a point tier; the active part of speech needs an interval tier");
  }
  if (sample_rate <= 0) {
    throw core::InputError("active speech: sample rate " + std::to_string(sample_rate) +
                           " Hz, expected a positive rate");
  }
  std::vector<Segment> segments;
  for (const corpora::Interval& interval : tier.intervals) {
    if (IsSilenceLabel(interval.text)) continue;
    const auto to_sample = [&](double t) {
      return std::clamp<std::int64_t>(std::llround(t * sample_rate), 0, total_samples);
    };
    AppendMerged(segments, to_sample(interval.xmin), to_sample(interval.xmax));
  }
  return segments;
}

void ActivityOptions::Check() const {
  if (!(frame_s > 0 && frame_s <= 1)) {
    throw core::InputError("activity detector: frame_s " + core::FormatNumber(frame_s) +
                           ", expected a duration in (0, 1] s");
  }
  if (!(threshold_db > 0)) {
    throw core::InputError("activity detector: threshold_db " + core::FormatNumber(threshold_db) +
                           ", expected > 0 dB");
  }
  if (!(hangover_s >= 0)) {
    throw core::InputError("activity detector: hangover_s " + core::FormatNumber(hangover_s) +
                           ", expected >= 0 s");
  }
}

std::vector<Segment> DetectActive(const Audio& speech, const ActivityOptions& options) {
  options.Check();
  if (speech.sample_rate <= 0) {
    throw core::InputError("activity detector: sample rate " + std::to_string(speech.sample_rate) +
                           " Hz, expected a positive rate");
  }
  const auto total = static_cast<std::int64_t>(speech.samples.size());
  const std::int64_t frame =
      std::max<std::int64_t>(1, std::llround(options.frame_s * speech.sample_rate));
  const std::int64_t hangover = std::llround(options.hangover_s * speech.sample_rate);
  std::vector<double> power;
  for (std::int64_t begin = 0; begin < total; begin += frame) {
    power.push_back(MeanPower(speech.samples, begin, std::min(total, begin + frame)));
  }
  const double loudest = power.empty() ? 0 : *std::max_element(power.begin(), power.end());
  if (!(loudest > 0)) throw core::InputError("activity detector: the speech is silent");
  const double threshold = loudest * std::pow(10.0, -options.threshold_db / 10);
  std::vector<Segment> segments;
  for (std::size_t f = 0; f < power.size(); ++f) {
    if (power[f] < threshold) continue;
    const std::int64_t begin = static_cast<std::int64_t>(f) * frame;
    AppendMerged(segments, begin, std::min(total, begin + frame + hangover));
  }
  return segments;
}

}  // namespace plavis::stimuli
