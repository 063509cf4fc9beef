#pragma once
// The perceptual model of the virtual participants (docs/EXPERIMENT-SIMULATE.md;
// docs/EXPERIMENT-SIMULATE.md "The model"): how a simulated listener-viewer identifies a VCV
// stimulus of experiment I (thesis section 5.4.1.1) among the design's consonant buttons.
//
// Auditory support (per response r, audio consonant c, SNR s, participant offset u):
//   P_A(s) = g + (1 - g - l) / (1 + exp(-(s - s50_A)/w + u))     (the synthetic log's nil curve,
//   analysis/synthetic_log.h: g = 0.1, l = 0.03, w = 6 dB, s50_A = -6 dB, u ~ N(0, 0.5²))
//   a_c = P_A(s);  a_r = (1 - P_A(s)) · q(c, r) / Σ_{k≠c} q(c, k) for r ≠ c, with the
//   phonetic similarity q(c, r) = (same manner ? 1 : rho_manner) · rho_place^|place_c - place_r|
//   (places ordered labial 0, coronal 1, postalveolar 2, dorsal 3): in noise the place of
//   articulation is lost first (Miller & Nicely 1955), so confusions grow as SNR falls and
//   stay among neighbours.
// Visual support (video consonant v, condition k, participant skill z):
//   V_k = exp(Δ_k · exp(σ_v z) / w), Δ_nil = 0, Δ_natural = 24 dB, Δ_plf = 15 dB (= the synthetic
//   log's s50 shifts, -6 - (-30) and -6 - (-21));  v_v = V_k;  v_r = V_k^h for r in the viseme
//   class of v (same visible lip shape, h = 0.5);  v_r = 1 otherwise. Nil carries no visual
//   information (every v_r = 1).
// Integration by Massaro's FLMP (Massaro 1987): P(r) = a_r v_r / Σ_k a_k v_k. With uniform
// auditory confusions and no viseme partners, logit P(correct) is the auditory logit plus Δ_k/w,
// i.e. the auditory curve shifted by Δ_k dB: the synthetic log's per-condition s50 values.
// McGurk stimuli (audio b, video g) follow from the same formula: b keeps its auditory support,
// the video pulls the answers to g and to its non-labial viseme partners, d first (the auditory
// neighbour of b).
// Response times: log-normal, median m0 + m1 · H(P)/log2(n) (H the entropy of the response
// distribution: uncertain answers are slower), log-sd sigma_rt, times a participant factor
// exp(σ_speed z).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/random.h"

namespace plavis::experiment {

struct PerceptualModelOptions {
  double guess = 0.1;            ///< g: chance among 10 buttons
  double lapse = 0.03;           ///< l: inattention at high SNR
  double width_db = 6;           ///< w: the psychometric slope
  double audio_s50_db = -6;      ///< s50_A: 50 % point of the auditory-alone logistic
  double offset_sd = 0.5;        ///< σ_u: between-participant auditory offset
  double rho_manner = 0.3;       ///< auditory similarity across manners of articulation
  double rho_place = 0.5;        ///< auditory similarity per place step
  double viseme_share = 0.5;     ///< h: visual support of a viseme partner, as a power of V_k
  double visual_skill_sd = 0.2;  ///< σ_v: lip-reading skill, log-scale on Δ_k
  /// Δ_k in dB per visual condition; a condition not listed gets `other_condition_gain_db`.
  std::map<std::string, double> condition_gain_db = {{"nil", 0}, {"natural", 24}, {"plf", 15}};
  double other_condition_gain_db = 15;  ///< e.g. experiment II's tracked point-light faces
  double rt_base_ms = 700;              ///< m0: median response time of a certain answer
  double rt_uncertainty_ms = 500;       ///< m1: added at maximal uncertainty
  double rt_log_sd = 0.35;              ///< sigma_rt
  double speed_sd = 0.2;                ///< σ_speed: between-participant speed (log scale)
  /// Throws InputError naming the option when a value is out of range.
  void Check() const;
};

/// One virtual participant's traits, drawn once from their seed.
struct VirtualTraits {
  double auditory_offset = 0;  ///< u ~ N(0, offset_sd²)
  double visual_skill = 0;     ///< z ~ N(0, 1)
  double speed = 0;            ///< z ~ N(0, 1)
};

/// Draws the traits (three Gaussians in this order: offset, skill, speed).
VirtualTraits DrawTraits(const PerceptualModelOptions& options, core::Rng& rng);

/// The model over a fixed button set.
class PerceptualModel {
 public:
  /// `labels`: the design's response labels, each one of the ten consonants of experiment I
  /// (SAMPA b d g v z Z R l m n). Throws InputError naming an unknown label.
  PerceptualModel(std::vector<std::string> labels, PerceptualModelOptions options);

  const std::vector<std::string>& labels() const { return labels_; }
  const PerceptualModelOptions& options() const { return options_; }

  /// P_A(s) of the header comment.
  double AuditoryCorrect(double snr_db, const VirtualTraits& traits) const;
  /// a_r over the labels (sums to 1). Throws InputError for an unknown consonant.
  std::vector<double> AuditorySupport(const std::string& audio_consonant, double snr_db,
                                      const VirtualTraits& traits) const;
  /// v_r over the labels (not normalised: FLMP only uses ratios).
  std::vector<double> VisualSupport(const std::string& video_consonant,
                                    const std::string& condition,
                                    const VirtualTraits& traits) const;
  /// The FLMP response distribution (sums to 1).
  std::vector<double> Probabilities(const std::string& audio_consonant,
                                    const std::string& video_consonant,
                                    const std::string& condition, double snr_db,
                                    const VirtualTraits& traits) const;
  /// The median response time of a distribution (m0 + m1 · H/log2 n) for these traits.
  double MedianRtMs(const std::vector<double>& probabilities, const VirtualTraits& traits) const;

  /// Draws a response index from `probabilities` (one uniform) and a response time (one
  /// Gaussian), in this order.
  int DrawResponse(const std::vector<double>& probabilities, core::Rng& rng) const;
  double DrawRtMs(const std::vector<double>& probabilities, const VirtualTraits& traits,
                  core::Rng& rng) const;

 private:
  int IndexOf(const std::string& consonant, const char* what) const;

  std::vector<std::string> labels_;
  PerceptualModelOptions options_;
  std::vector<int> manner_, place_, viseme_;
};

}  // namespace plavis::experiment
