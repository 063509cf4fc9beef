#include "corpora/study/robustness_options.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/text.h"
#include "corpora/study/study_options.h"

namespace plavis::study {

const char* RobustnessFactorKey(RobustnessFactor factor) {
  switch (factor) {
    case RobustnessFactor::kNoise:
      return "noise_sigma";
    case RobustnessFactor::kGain:
      return "gain";
    case RobustnessFactor::kHeadMotion:
      return "head_motion_mm";
  }
  return "";
}

double ReferenceLevel(RobustnessFactor factor) {
  return factor == RobustnessFactor::kGain ? 1.0 : 0.0;
}

RobustnessOptions::RobustnessOptions() : kinds(AllKinds()) {}

const std::vector<double>& RobustnessOptions::Levels(RobustnessFactor factor) const {
  switch (factor) {
    case RobustnessFactor::kNoise:
      return noise_sigmas;
    case RobustnessFactor::kGain:
      return gains;
    case RobustnessFactor::kHeadMotion:
      return head_motion_mm;
  }
  return noise_sigmas;
}

namespace {

void CheckLadder(const std::vector<double>& levels, const char* option, double low, double high,
                 bool low_open) {
  if (levels.empty()) throw core::InputError(std::string(option) + ": at least one level");
  for (const double v : levels) {
    if (!std::isfinite(v) || v > high || (low_open ? v <= low : v < low)) {
      throw core::InputError(core::Format("%s: %g, expected levels %s %g and ≤ %g", option, v,
                                          low_open ? ">" : "≥", low, high));
    }
  }
}

/// Sorted, without repeats, with `reference`; for --quick, the reference and the level
/// farthest from it only.
std::vector<double> Ladder(std::vector<double> levels, double reference, bool quick) {
  levels.push_back(reference);
  std::sort(levels.begin(), levels.end());
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
  if (quick && levels.size() > 2) {
    double far = reference;
    for (const double v : levels)
      if (std::abs(v - reference) > std::abs(far - reference)) far = v;
    levels = {std::min(far, reference), std::max(far, reference)};
  }
  return levels;
}

}  // namespace

void RobustnessOptions::Check() const {
  if (out.empty()) throw core::InputError("--out: the folder to write is required");
  if (model.empty())
    throw core::InputError("--model: a model folder with its appearance models is required");
  if (looks.empty()) throw core::InputError("--looks: at least one look");
  for (const std::string& look : looks) {
    if (look != "beads" && look != "teleconference")
      throw core::InputError("--looks: '" + look + "', expected beads or teleconference");
  }
  if (kinds.empty()) throw core::InputError("--kinds: at least one appearance model");
  if (sentences < 1 || sentences > kThesisSentenceCount) {
    throw core::InputError("--sentences: expected 1 … 77 or all, got " + std::to_string(sentences));
  }
  CheckLadder(noise_sigmas, "--noise-sigmas", 0, 128, false);
  CheckLadder(gains, "--gains", 0, 10, true);
  CheckLadder(head_motion_mm, "--head-motion-mm", 0, 20, false);
  if (!std::isfinite(head_motion_deg_per_mm) || head_motion_deg_per_mm < 0 ||
      head_motion_deg_per_mm > 5) {
    throw core::InputError(
        core::Format("--head-motion-deg-per-mm: expected 0 … 5, got %g", head_motion_deg_per_mm));
  }
  if (threads < 1 || threads > 64)
    throw core::InputError("--threads: expected 1 … 64, got " + std::to_string(threads));
  search.Check();
}

RobustnessOptions RobustnessOptions::Effective() const {
  RobustnessOptions o = *this;
  if (quick) {
    o.sentences = std::min(o.sentences, 1);
    o.looks.resize(std::min<std::size_t>(o.looks.size(), 1));
  }
  o.noise_sigmas = Ladder(o.noise_sigmas, ReferenceLevel(RobustnessFactor::kNoise), quick);
  o.gains = Ladder(o.gains, ReferenceLevel(RobustnessFactor::kGain), quick);
  o.head_motion_mm = Ladder(o.head_motion_mm, ReferenceLevel(RobustnessFactor::kHeadMotion), quick);
  return o;
}

std::vector<double> ParseLevels(std::string_view list, std::string_view option) {
  std::vector<double> levels;
  for (const std::string_view item : core::Split(list, ',')) {
    const std::string text(core::Trim(item));
    const auto v = core::ParseDouble(text);
    if (!v || !std::isfinite(*v)) {
      throw core::InputError(std::string(option) + ": '" + text +
                             "', expected a comma-separated list of numbers");
    }
    levels.push_back(*v);
  }
  if (levels.empty()) throw core::InputError(std::string(option) + ": at least one level");
  return levels;
}

}  // namespace plavis::study
