#include "corpora/speaker/utterance.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/text.h"

namespace plavis::speaker {
namespace {

enum class Kind { kSilence, kVowel, kSemivowel, kConsonant };

Kind KindOf(const TimedPhone& phone, std::size_t index) {
  if (phone.sampa.empty() || phone.sampa == "_") return Kind::kSilence;
  const std::optional<PhonemeClass> c = ClassOf(phone.sampa);
  if (!c) {
    // TargetOf's message lists the known phonemes.
    try {
      TargetOf(phone.sampa);
    } catch (const core::InputError& e) {
      throw core::InputError(core::Format("phone %zu ('%s'): ", index + 1, phone.sampa.c_str()) +
                             e.what());
    }
    throw core::InputError(
        core::Format("phone %zu ('%s'): not a single phoneme", index + 1, phone.sampa.c_str()));
  }
  switch (*c) {
    case PhonemeClass::kVowel:
      return Kind::kVowel;
    case PhonemeClass::kSemivowel:
      return Kind::kSemivowel;
    case PhonemeClass::kConsonant:
      break;
  }
  return Kind::kConsonant;
}

struct Keyframe {
  double t;
  Controls c;
};

Controls Blend(const Controls& a, const Controls& b, double s) {
  const auto mix = [s](double x, double y) { return x + (y - x) * s; };
  Controls c;
  c.jaw_open_deg = mix(a.jaw_open_deg, b.jaw_open_deg);
  c.jaw_protrusion_mm = mix(a.jaw_protrusion_mm, b.jaw_protrusion_mm);
  c.lip_rounding = mix(a.lip_rounding, b.lip_rounding);
  c.lip_protrusion_mm = mix(a.lip_protrusion_mm, b.lip_protrusion_mm);
  c.lower_lip_raise_mm = mix(a.lower_lip_raise_mm, b.lower_lip_raise_mm);
  c.upper_lip_raise_mm = mix(a.upper_lip_raise_mm, b.upper_lip_raise_mm);
  c.smile = mix(a.smile, b.smile);
  c.larynx_mm = mix(a.larynx_mm, b.larynx_mm);
  return c;
}

bool Bilabial(const std::string& sampa) { return sampa == "p" || sampa == "b" || sampa == "m"; }

}  // namespace

void ArticulationOptions::Check() const {
  if (!(fps > 0) || !std::isfinite(fps)) {
    throw core::InputError(core::Format("articulation: fps = %g, expected > 0", fps));
  }
  if (!(rest_lead_s >= 0) || !std::isfinite(rest_lead_s)) {
    throw core::InputError(
        core::Format("articulation: rest_lead_s = %g, expected >= 0", rest_lead_s));
  }
  if (!(closure_hold_fraction >= 0 && closure_hold_fraction < 1)) {
    throw core::InputError(core::Format(
        "articulation: closure_hold_fraction = %g, expected in [0, 1)", closure_hold_fraction));
  }
}

namespace {

/// The utterance's phones, checked, with the uncovered time as silences, and their kinds.
struct Segments {
  std::vector<TimedPhone> seq;
  std::vector<Kind> kinds;
  void Add(const TimedPhone& p, Kind kind) {
    seq.push_back(p);
    kinds.push_back(kind);
  }
};

Segments CheckedSegments(const std::vector<TimedPhone>& phones, double duration_s) {
  Segments out;
  double previous_end = 0;
  for (std::size_t i = 0; i < phones.size(); ++i) {
    const TimedPhone& p = phones[i];
    const std::string name = core::Format("phone %zu ('%s')", i + 1, p.sampa.c_str());
    if (!(p.end_s > p.start_s) || !std::isfinite(p.start_s) || !std::isfinite(p.end_s)) {
      throw core::InputError(
          core::Format("%s: [%g, %g] s, expected start < end", name.c_str(), p.start_s, p.end_s));
    }
    if (p.start_s < previous_end - 1e-9) {
      throw core::InputError(core::Format(
          "%s: starts at %g s, before the previous phone ends (%g s): phones must be in order "
          "and must not overlap",
          name.c_str(), p.start_s, previous_end));
    }
    if (p.start_s < 0 || p.end_s > duration_s + 1e-9) {
      throw core::InputError(core::Format("%s: [%g, %g] s lies outside the utterance [0, %g] s",
                                          name.c_str(), p.start_s, p.end_s, duration_s));
    }
    const Kind kind = KindOf(p, i);
    if (p.start_s > previous_end + 1e-9) out.Add({previous_end, p.start_s, ""}, Kind::kSilence);
    out.Add(p, kind);
    previous_end = p.end_s;
  }
  if (previous_end < duration_s - 1e-9) out.Add({previous_end, duration_s, ""}, Kind::kSilence);
  return out;
}

/// The vowel context of consonant i: the next vowel or semi-vowel (its vowel: [twa] is rounded
/// from the [t], as [utu]) before a silence, else the previous one, else [9].
std::string ContextOf(const Segments& s, std::size_t i) {
  const auto voiced = [&](std::size_t j) {
    return s.kinds[j] == Kind::kVowel || s.kinds[j] == Kind::kSemivowel;
  };
  std::string vowel;
  for (std::size_t j = i + 1; j < s.seq.size() && s.kinds[j] != Kind::kSilence; ++j) {
    if (voiced(j)) {
      vowel = ContextVowel(s.seq[j].sampa);
      break;
    }
  }
  for (std::size_t j = i; vowel.empty() && j-- > 0 && s.kinds[j] != Kind::kSilence;) {
    if (voiced(j)) vowel = ContextVowel(s.seq[j].sampa);
  }
  if (vowel.empty()) vowel = "9";
  return vowel;
}

/// The keyframes: rest in silences (held from rest_lead_s after their start to rest_lead_s
/// before their end), each vowel's target at its centre, each consonant's in its context (a
/// bilabial closure held over closure_hold_fraction of it).
std::vector<Keyframe> Keyframes(const Segments& segments, double duration_s,
                                const ArticulationOptions& options) {
  const Controls rest = TargetOf("rest");
  std::vector<Keyframe> keys;
  for (std::size_t i = 0; i < segments.seq.size(); ++i) {
    const TimedPhone& p = segments.seq[i];
    const double centre = (p.start_s + p.end_s) / 2;
    switch (segments.kinds[i]) {
      case Kind::kSilence: {
        double a = p.start_s <= 1e-9 ? 0.0 : p.start_s + options.rest_lead_s;
        double b = p.end_s >= duration_s - 1e-9 ? duration_s : p.end_s - options.rest_lead_s;
        if (a > b) a = b = centre;
        keys.push_back({a, rest});
        if (b > a) keys.push_back({b, rest});
        break;
      }
      case Kind::kVowel:
      case Kind::kSemivowel:
        keys.push_back({centre, TargetOf(p.sampa)});
        break;
      case Kind::kConsonant: {
        const std::string vowel = ContextOf(segments, i);
        const Controls target = TargetOf(vowel + p.sampa + vowel);
        if (Bilabial(p.sampa) && options.closure_hold_fraction > 0) {
          const double half = options.closure_hold_fraction * (p.end_s - p.start_s) / 2;
          keys.push_back({centre - half, target});
          keys.push_back({centre + half, target});
        } else {
          keys.push_back({centre, target});
        }
        break;
      }
    }
  }
  return keys;
}

/// The controls at every frame: the keyframes joined by minimum-jerk (quintic) blends.
std::vector<Controls> SampleKeyframes(const std::vector<Keyframe>& keys, double duration_s,
                                      double fps) {
  const auto frames = static_cast<std::size_t>(std::ceil(duration_s * fps - 1e-9));
  std::vector<Controls> out;
  out.reserve(frames);
  std::size_t next = 0;  // first keyframe after t
  for (std::size_t k = 0; k < frames; ++k) {
    const double t = static_cast<double>(k) / fps;
    while (next < keys.size() && keys[next].t <= t) ++next;
    if (next == 0) {
      out.push_back(keys.front().c);
    } else if (next == keys.size()) {
      out.push_back(keys.back().c);
    } else {
      const Keyframe& a = keys[next - 1];
      const Keyframe& b = keys[next];
      const double tau = (t - a.t) / (b.t - a.t);
      const double s = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
      out.push_back(Blend(a.c, b.c, s));
    }
  }
  return out;
}

}  // namespace

std::vector<Controls> ControlTrack(const std::vector<TimedPhone>& phones, double duration_s,
                                   const ArticulationOptions& options) {
  options.Check();
  if (!(duration_s > 0) || !std::isfinite(duration_s)) {
    throw core::InputError(core::Format("utterance: duration %g s, expected > 0", duration_s));
  }
  const Segments segments = CheckedSegments(phones, duration_s);
  return SampleKeyframes(Keyframes(segments, duration_s, options), duration_s, options.fps);
}

std::vector<Posture> ArticulateTrack(const VirtualSpeaker& speaker,
                                     const std::vector<Controls>& controls,
                                     std::uint64_t token_seed) {
  std::vector<Posture> out;
  out.reserve(controls.size());
  for (const Controls& c : controls) out.push_back(speaker.Articulate(c, token_seed));
  return out;
}

}  // namespace plavis::speaker
