#pragma once
// The sentences of one look pooled (thesis 4.2.2.2, fig. 4.4-4.5: "Sur l'ensemble des 77
// phrases les postures articulatoires 3D ... ont été échantillonnées aux centres des
// réalisations acoustiques"): per appearance model, the 3D RMS errors of every frame and at the
// acoustic centres of every sentence put together, the lip-descriptor errors there, the
// neutral-posture baseline and the modelling error, and the tracker's cost in evaluations and
// time.

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "core/json.h"
#include "corpora/study/sentence_takes.h"

namespace plavis::study {

/// A sentence's evaluation.json read back into the per-frame series the pooling needs.
struct SentenceSeries {
  std::vector<int> centre_frames;  ///< labels.phones[].frame
  std::vector<bool> centre_vowel;  ///< labels.phones[].vowel
  std::vector<double> neutral_rms;
  std::vector<double> modelling;
  /// per track (the kinds' order): rms_mm per frame, and |track − truth| of A, B, Pi, Ps
  std::vector<std::vector<double>> rms;
  std::vector<std::array<std::vector<double>, 4>> lip_error;
};
/// Reads the series of `kinds` from an evaluation document (tracker/eval's evaluation.json:
/// truth.per_frame.{A,B,Pi,Ps}, tracks.<kind>.per_frame.{rms_mm,A,B,Pi,Ps}, neutral.per_frame.
/// rms_mm, modelling.values, labels.phones). Throws core::InputError naming the missing key.
SentenceSeries ReadSentenceSeries(const core::Json& evaluation,
                                  const std::vector<std::string>& kinds);

/// The pooled summary of one look (docs/TRACKING-STUDY.md, study.json "sentences.<look>"):
/// "sentences" (one row each: id, text, folder, evaluation page, frames, per-kind medians and
/// speed), "frames", "centres" {samples, vowels, consonants}, "neutral" and "modelling", and per
/// kind in "tracks": frames {rms_mm stats, lip_mm, lip_rms_mm, values}, centres {the same,
/// vowels, consonants}, frames_above_3mm, evals_per_frame {mean, median, p95},
/// frames_per_second (all its frames over all its tracking time), seconds, frames_at_budget.
/// Lip errors: median of |error| (lip_mm) and RMS (lip_rms_mm, the thesis's fig. 4.5).
core::Json SummariseSentences(const std::vector<SentenceRun>& runs,
                              const std::vector<std::string>& kinds,
                              const std::filesystem::path& root);

/// Frames above this 3D RMS count as a loss of track (docs/TRACKING-STUDY.md: "no frame above 3
/// mm").
inline constexpr double kLostTrackMm = 3.0;

}  // namespace plavis::study
