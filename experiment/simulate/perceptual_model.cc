#include "experiment/simulate/perceptual_model.h"

#include <cmath>
#include <cstdlib>
#include <utility>

#include "core/error.h"

namespace plavis::experiment {
namespace {

/// Phonetic features of the ten voiced consonants of experiment I (thesis section 5.4.1.1; SAMPA).
/// manner: 0 stop, 1 fricative, 2 liquid, 3 nasal. place: 0 labial (bilabial, labiodental),
/// 1 coronal, 2 postalveolar, 3 dorsal (velar, uvular). viseme: 0 bilabial {b m}, 1
/// labiodental {v}, 2 protruded postalveolar {Z}, 3 the lips-open group whose tongue place is
/// hidden {d g z R l n}.
struct Features {
  const char* label;
  int manner, place, viseme;
};
constexpr Features kFeatures[] = {{"b", 0, 0, 0}, {"d", 0, 1, 3}, {"g", 0, 3, 3}, {"v", 1, 0, 1},
                                  {"z", 1, 1, 3}, {"Z", 1, 2, 2}, {"R", 1, 3, 3}, {"l", 2, 1, 3},
                                  {"m", 3, 0, 0}, {"n", 3, 1, 3}};

void Require(bool ok, const char* name, const char* expected) {
  if (!ok)
    throw core::InputError(std::string("perceptual model option ") + name + ": expected " +
                           expected);
}

}  // namespace

void PerceptualModelOptions::Check() const {
  Require(guess >= 0 && lapse >= 0 && guess + lapse < 1, "guess/lapse",
          "guess >= 0, lapse >= 0 and guess + lapse < 1");
  Require(width_db > 0, "width_db", "> 0");
  Require(std::isfinite(audio_s50_db), "audio_s50_db", "a finite number of dB");
  Require(offset_sd >= 0 && visual_skill_sd >= 0 && speed_sd >= 0,
          "offset_sd/visual_skill_sd/"
          "speed_sd",
          ">= 0");
  Require(rho_manner > 0 && rho_manner <= 1, "rho_manner", "in (0, 1]");
  Require(rho_place > 0 && rho_place <= 1, "rho_place", "in (0, 1]");
  Require(viseme_share >= 0 && viseme_share <= 1, "viseme_share", "in [0, 1]");
  for (const auto& [name, gain] : condition_gain_db)
    Require(gain >= 0 && std::isfinite(gain), "condition_gain_db", ">= 0 dB for every condition");
  Require(other_condition_gain_db >= 0, "other_condition_gain_db", ">= 0 dB");
  Require(rt_base_ms > 0 && rt_uncertainty_ms >= 0 && rt_log_sd >= 0, "rt_*",
          "rt_base_ms > 0, rt_uncertainty_ms >= 0, rt_log_sd >= 0");
}

VirtualTraits DrawTraits(const PerceptualModelOptions& options, core::Rng& rng) {
  VirtualTraits t;
  t.auditory_offset = options.offset_sd * core::Gaussian(rng);
  t.visual_skill = core::Gaussian(rng);
  t.speed = core::Gaussian(rng);
  return t;
}

PerceptualModel::PerceptualModel(std::vector<std::string> labels, PerceptualModelOptions options)
    : labels_(std::move(labels)), options_(std::move(options)) {
  options_.Check();
  if (labels_.size() < 2) throw core::InputError("perceptual model: expected at least 2 buttons");
  for (const std::string& label : labels_) {
    const Features* found = nullptr;
    for (const Features& f : kFeatures)
      if (label == f.label) found = &f;
    if (found == nullptr)
      throw core::InputError("perceptual model: response button \"" + label +
                             "\" is not one of the consonants it knows (b d g v z Z R l m n)");
    manner_.push_back(found->manner);
    place_.push_back(found->place);
    viseme_.push_back(found->viseme);
  }
}

int PerceptualModel::IndexOf(const std::string& consonant, const char* what) const {
  for (std::size_t i = 0; i < labels_.size(); ++i)
    if (labels_[i] == consonant) return static_cast<int>(i);
  throw core::InputError(std::string("perceptual model: ") + what + " \"" + consonant +
                         "\" is not a response button of the design");
}

double PerceptualModel::AuditoryCorrect(double snr_db, const VirtualTraits& traits) const {
  const PerceptualModelOptions& o = options_;
  return o.guess + (1 - o.guess - o.lapse) / (1 + std::exp(-(snr_db - o.audio_s50_db) / o.width_db +
                                                           traits.auditory_offset));
}

std::vector<double> PerceptualModel::AuditorySupport(const std::string& audio_consonant,
                                                     double snr_db,
                                                     const VirtualTraits& traits) const {
  const int c = IndexOf(audio_consonant, "audio consonant");
  const std::size_t n = labels_.size();
  std::vector<double> q(n, 0.0);
  double sum = 0;
  for (std::size_t r = 0; r < n; ++r) {
    if (static_cast<int>(r) == c) continue;
    q[r] = (manner_[r] == manner_[c] ? 1.0 : options_.rho_manner) *
           std::pow(options_.rho_place, std::abs(place_[r] - place_[c]));
    sum += q[r];
  }
  const double pa = AuditoryCorrect(snr_db, traits);
  std::vector<double> a(n);
  for (std::size_t r = 0; r < n; ++r) a[r] = static_cast<int>(r) == c ? pa : (1 - pa) * q[r] / sum;
  return a;
}

std::vector<double> PerceptualModel::VisualSupport(const std::string& video_consonant,
                                                   const std::string& condition,
                                                   const VirtualTraits& traits) const {
  const int v = IndexOf(video_consonant, "video consonant");
  const auto it = options_.condition_gain_db.find(condition);
  const double gain_db =
      it != options_.condition_gain_db.end() ? it->second : options_.other_condition_gain_db;
  const double big_v = std::exp(gain_db * std::exp(options_.visual_skill_sd * traits.visual_skill) /
                                options_.width_db);
  std::vector<double> s(labels_.size(), 1.0);
  for (std::size_t r = 0; r < labels_.size(); ++r) {
    if (static_cast<int>(r) == v)
      s[r] = big_v;
    else if (viseme_[r] == viseme_[v])
      s[r] = std::pow(big_v, options_.viseme_share);
  }
  return s;
}

std::vector<double> PerceptualModel::Probabilities(const std::string& audio_consonant,
                                                   const std::string& video_consonant,
                                                   const std::string& condition, double snr_db,
                                                   const VirtualTraits& traits) const {
  // FLMP (Massaro 1987): the support of each response is the product of its auditory and its
  // visual support, normalised over the responses.
  const std::vector<double> a = AuditorySupport(audio_consonant, snr_db, traits);
  const std::vector<double> v = VisualSupport(video_consonant, condition, traits);
  std::vector<double> p(a.size());
  double sum = 0;
  for (std::size_t r = 0; r < a.size(); ++r) sum += p[r] = a[r] * v[r];
  for (double& x : p) x /= sum;
  return p;
}

double PerceptualModel::MedianRtMs(const std::vector<double>& probabilities,
                                   const VirtualTraits& traits) const {
  double h = 0;
  for (double p : probabilities)
    if (p > 0) h -= p * std::log2(p);
  const double h_max = std::log2(static_cast<double>(probabilities.size()));
  return (options_.rt_base_ms + options_.rt_uncertainty_ms * h / h_max) *
         std::exp(options_.speed_sd * traits.speed);
}

int PerceptualModel::DrawResponse(const std::vector<double>& probabilities, core::Rng& rng) const {
  const double u = core::UniformUnit(rng);
  double cumulative = 0;
  for (std::size_t r = 0; r < probabilities.size(); ++r) {
    cumulative += probabilities[r];
    if (u < cumulative) return static_cast<int>(r);
  }
  return static_cast<int>(probabilities.size()) - 1;  // u within rounding of 1
}

double PerceptualModel::DrawRtMs(const std::vector<double>& probabilities,
                                 const VirtualTraits& traits, core::Rng& rng) const {
  return MedianRtMs(probabilities, traits) * std::exp(options_.rt_log_sd * core::Gaussian(rng));
}

}  // namespace plavis::experiment
