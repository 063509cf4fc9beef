#include "stimuli/set/landmarks.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "stimuli/audio/activity.h"

namespace plavis::stimuli {

VcvLandmarks LandmarksFromLabels(const corpora::TextGrid& labels, const std::string& token) {
  const corpora::Tier* tier = labels.Find("phones");
  if (!tier) throw core::InputError("token '" + token + "': its labels have no tier 'phones'");
  std::vector<const corpora::Interval*> phones;
  for (const auto& iv : tier->intervals)
    if (!IsSilenceLabel(iv.text)) phones.push_back(&iv);
  if (phones.size() != 3)
    throw core::InputError("token '" + token + "': expected 3 labelled phones (V C V), got " +
                           std::to_string(phones.size()));
  return {phones[0]->xmin, phones[2]->xmin};
}

VcvLandmarks LandmarksFromEnvelope(const Audio& audio) {
  const int rate = audio.sample_rate;
  const int win = std::max(1, rate / 100), hop = std::max(1, rate / 200);
  std::vector<double> env;
  for (std::size_t start = 0; start + win <= audio.samples.size(); start += hop) {
    double e = 0;
    for (int i = 0; i < win; ++i) e += double(audio.samples[start + i]) * audio.samples[start + i];
    env.push_back(std::sqrt(e / win));
  }
  if (env.size() < 20) throw core::InputError("envelope landmarks: audio shorter than 0.1 s");
  // The consonant is the frame with the deepest dip between two louder parts: the largest
  // min(max before, max after) / level. The vowels are the maxima on either side of it.
  const int n = static_cast<int>(env.size());
  std::vector<double> before(n), after(n);
  for (int i = 0; i < n; ++i) before[i] = std::max(env[i], i > 0 ? before[i - 1] : 0.0);
  for (int i = n - 1; i >= 0; --i) after[i] = std::max(env[i], i + 1 < n ? after[i + 1] : 0.0);
  const double floor = 1e-9 * after[0];
  int dip = -1;
  double best = 0;
  for (int i = 1; i + 1 < n; ++i) {
    const double score = std::min(before[i], after[i]) / (env[i] + floor);
    if (score > best) {
      best = score;
      dip = i;
    }
  }
  if (dip < 0 || best < 2) throw core::InputError("envelope landmarks: no consonant dip found");
  const int p1 = static_cast<int>(std::max_element(env.begin(), env.begin() + dip) - env.begin());
  const int p2 = static_cast<int>(std::max_element(env.begin() + dip, env.end()) - env.begin());
  int release = dip;
  while (release < p2 && env[release] < 0.5 * env[p2]) ++release;
  int onset = 0;
  while (onset < p1 && env[onset] < 0.5 * env[p1]) ++onset;
  // Frame centres.
  auto t = [&](int i) { return (i * hop + win / 2.0) / rate; };
  return {t(onset), t(release)};
}

}  // namespace plavis::stimuli
