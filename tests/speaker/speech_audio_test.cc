#include "corpora/speaker/speech_audio.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/error.h"
#include "corpora/labels/sampa.h"
#include "stimuli/audio/activity.h"
#include "stimuli/audio/mix.h"
#include "stimuli/audio/noise.h"

namespace plavis::speaker {
namespace {

// The stimulus build's bound on the achieved SNR of a file (docs/STIMULI.md, "Audio in noise").
constexpr double kSnrToleranceDb = 0.05;

using Phones = std::vector<std::string>;

// The non-silent labels of the phones tier, in order.
Phones PhoneLabels(const Utterance& utterance) {
  Phones out;
  for (const corpora::Interval& interval : utterance.labels.Find("phones")->intervals) {
    if (!interval.text.empty()) out.push_back(interval.text);
  }
  return out;
}

// RMS of the audio over [xmin, xmax) seconds, by hand.
double Rms(const stimuli::Audio& audio, double xmin, double xmax) {
  const auto begin = static_cast<std::size_t>(std::llround(xmin * audio.sample_rate));
  const auto end = static_cast<std::size_t>(std::llround(xmax * audio.sample_rate));
  double sum = 0;
  for (std::size_t i = begin; i < end; ++i) sum += double(audio.samples[i]) * audio.samples[i];
  return end > begin ? std::sqrt(sum / double(end - begin)) : 0;
}

TEST(SpeechAudio, AbaHasThreePhonesBetweenSilences) {
  const Utterance aba = SpeakLogatome("aba");
  EXPECT_EQ(aba.audio.sample_rate, 22050);
  const corpora::Tier* phones = aba.labels.Find("phones");
  ASSERT_NE(phones, nullptr);
  ASSERT_EQ(phones->intervals.size(), 5u);
  const Phones expected{"", "a", "b", "a", ""};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(phones->intervals[i].text, expected[i]) << i;
  // Covers [0, duration], the audio's length: samples / 22050.
  const double duration = double(aba.audio.samples.size()) / 22050;
  EXPECT_EQ(aba.labels.xmin, 0.0);
  EXPECT_DOUBLE_EQ(aba.labels.xmax, duration);
  EXPECT_EQ(phones->intervals.front().xmin, 0.0);
  EXPECT_DOUBLE_EQ(phones->intervals.back().xmax, duration);
  for (std::size_t i = 1; i < 5; ++i) {
    EXPECT_EQ(phones->intervals[i].xmin, phones->intervals[i - 1].xmax);
  }
  // The default 0.2 s of silence before the speech.
  EXPECT_NEAR(phones->intervals[0].xmax, 0.2, 1.0 / 22050);
  for (std::size_t i = 1; i <= 3; ++i) {
    const double length = phones->intervals[i].xmax - phones->intervals[i].xmin;
    EXPECT_GE(length, 0.040) << phones->intervals[i].text;
    EXPECT_LE(length, 0.400) << phones->intervals[i].text;
  }
  // Louder in the vowels than in the silences, and the [b] closure far below the vowels.
  const double lead = Rms(aba.audio, phones->intervals[0].xmin, phones->intervals[0].xmax);
  const double a1 = Rms(aba.audio, phones->intervals[1].xmin, phones->intervals[1].xmax);
  const double b = Rms(aba.audio, phones->intervals[2].xmin, phones->intervals[2].xmax);
  const double a2 = Rms(aba.audio, phones->intervals[3].xmin, phones->intervals[3].xmax);
  const double trail = Rms(aba.audio, phones->intervals[4].xmin, phones->intervals[4].xmax);
  std::printf("aba RMS (dBFS): a %.1f, b %.1f, a %.1f\n", 20 * std::log10(a1), 20 * std::log10(b),
              20 * std::log10(a2));  // the figures of docs/notes-audio.md
  EXPECT_EQ(lead, 0.0);
  EXPECT_GT(a1, 0.01);
  EXPECT_GT(a2, 0.01);
  EXPECT_LT(trail, 0.1 * std::min(a1, a2));
  EXPECT_LT(b, 0.3 * std::min(a1, a2));
}

TEST(SpeechAudio, DeterministicAcrossCalls) {
  const Utterance first = SpeakLogatome("aSa");
  const Utterance second = SpeakLogatome("aSa");
  EXPECT_EQ(first.audio.samples, second.audio.samples);
  EXPECT_EQ(corpora::FormatTextGrid(first.labels), corpora::FormatTextGrid(second.labels));
}

TEST(SpeechAudio, TheThirtyVcvOfExperimentOne) {
  for (const char* vowel : {"a", "i", "u"}) {
    for (const char* consonant : {"b", "d", "g", "v", "z", "Z", "R", "l", "m", "n"}) {
      const std::string word = std::string(vowel) + consonant + vowel;
      const Utterance vcv = SpeakLogatome(word);
      EXPECT_EQ(PhoneLabels(vcv), (Phones{vowel, consonant, vowel})) << word;
      std::string line = word + " (ms):";
      for (const corpora::Interval& interval : vcv.labels.Find("phones")->intervals) {
        line += " " + (interval.text.empty() ? std::string("_") : interval.text) + " " +
                std::to_string(std::lround(1000 * (interval.xmax - interval.xmin)));
        if (interval.text.empty()) continue;
        const double length = interval.xmax - interval.xmin;
        // espeak-ng's French intervocalic /R/ is a 15-ms tap (measured, docs/notes-audio.md);
        // every other phone lasts from 40 to 400 ms.
        EXPECT_GE(length, interval.text == "R" ? 0.010 : 0.040) << word << " " << interval.text;
        EXPECT_LE(length, interval.text == "R" ? 0.030 : 0.400) << word << " " << interval.text;
      }
      std::printf("%s\n", line.c_str());  // the figures of docs/notes-audio.md
    }
  }
}

TEST(SpeechAudio, TextHasWordsAndEspeaksPronunciation) {
  const Utterance utterance = SpeakText("Bonjour tout le monde.");
  // espeak_TextToPhonemes gives "bO~Z'ur tulm'O~d" for this text (the schwa of "le" elided):
  // in SAMPA, b o~ Z u R t u l m o~ d.
  EXPECT_EQ(PhoneLabels(utterance),
            (Phones{"b", "o~", "Z", "u", "R", "t", "u", "l", "m", "o~", "d"}));
  const corpora::Tier* words = utterance.labels.Find("words");
  ASSERT_NE(words, nullptr);
  Phones labels;
  for (const corpora::Interval& interval : words->intervals) {
    if (!interval.text.empty()) labels.push_back(interval.text);
  }
  // espeak-ng reads "tout le monde" from its dictionary as one word (one word event).
  EXPECT_EQ(labels, (Phones{"Bonjour", "tout le monde"}));
  EXPECT_DOUBLE_EQ(words->intervals.back().xmax, utterance.audio.duration_s());
  // Accented words are cut at characters, not bytes.
  const Utterance accents = SpeakText("Été très chaud !");
  Phones accented;
  for (const corpora::Interval& interval : accents.labels.Find("words")->intervals) {
    if (!interval.text.empty()) accented.push_back(interval.text);
  }
  EXPECT_EQ(accented, (Phones{"Été", "très", "chaud"}));
}

TEST(SpeechAudio, EspeakMnemonics) {
  EXPECT_EQ(EspeakPhonemeInput({"a", "b", "a"}), "[[a'ba]]");
  EXPECT_EQ(EspeakPhonemeInput({"a~", "b", "a~"}), "[[A~'bA~]]");
  EXPECT_EQ(EspeakPhonemeInput({"u", "Z", "u"}), "[[u'Zu]]");
  EXPECT_EQ(EspeakPhonemeInput({"a", "p", "l", "a"}), "[[a'pla]]");
  EXPECT_EQ(EspeakPhonemeInput({"2", "R", "9~", "J", "a"}), "[[YrW~'n^a]]");
  EXPECT_EQ(EspeakPhonemeInput({"a"}), "[['a]]");
  EXPECT_THROW(EspeakPhonemeInput({"a", "H", "a"}), core::InputError);
  EXPECT_EQ(IpaToSampa("ʁ"), "R");
  EXPECT_EQ(IpaToSampa("ɑ̃"), "a~");
  EXPECT_EQ(IpaToSampa("ˈœ̃"), "9~");
  EXPECT_EQ(IpaToSampa("ə-"), "@");
  EXPECT_EQ(IpaToSampa("ɡ"), "g");
  EXPECT_EQ(IpaToSampa("ɪ"), std::nullopt);
}

TEST(SpeechAudio, NasalAndFrontRoundedVowels) {
  EXPECT_EQ(PhoneLabels(SpeakLogatome("a~ba~")), (Phones{"a~", "b", "a~"}));
  EXPECT_EQ(PhoneLabels(SpeakLogatome("2b9")), (Phones{"2", "b", "9"}));
  EXPECT_EQ(PhoneLabels(SpeakLogatome("e~So~")), (Phones{"e~", "S", "o~"}));
}

TEST(SpeechAudio, InputErrors) {
  EXPECT_THROW(SpeakLogatome("ara"), core::InputError);  // 'r' is not French SAMPA
  EXPECT_THROW(SpeakLogatome("aHa"), core::InputError);
  EXPECT_THROW(SpeakLogatome(""), core::InputError);
  EXPECT_THROW(SpeakText("  "), core::InputError);
  SpeechOptions options;
  options.rate_wpm = 50;
  try {
    SpeakLogatome("aba", options);
    FAIL() << "no error";
  } catch (const core::InputError& error) {
    EXPECT_EQ(std::string(error.what()),
              "speech: rate_wpm 50, expected 80 to 450 words per minute");
  }
  options = {};
  options.voice = "no-such-voice";
  EXPECT_THROW(SpeakLogatome("aba", options), core::InputError);
}

TEST(SpeechAudio, SlowerRateGivesLongerSpeech) {
  SpeechOptions slow;
  slow.rate_wpm = 80;
  SpeechOptions fast;
  fast.rate_wpm = 300;
  EXPECT_GT(SpeakLogatome("aba", slow).audio.samples.size(),
            SpeakLogatome("aba", fast).audio.samples.size());
}

TEST(SpeechAudio, DefaultLevelHeadroomInWhiteNoise) {
  // [aba] at the default -38 dBFS: at -24 dB SNR the noise RMS is -14 dBFS, full scale is
  // 10^(14/20) = 5.01 sigma, and a noise sample passes it with probability
  // erfc(5.01 / sqrt 2) = 5.39e-7; over the 18 262 samples of [aba] that is 0.98 % of the seeds
  // (19.6 of 2000 seeds, binomial sd 4.4; the speech adds a little). At -18 dB, 10 sigma: never.
  const Utterance aba = SpeakLogatome("aba");
  const std::vector<stimuli::Segment> active = stimuli::ActiveFromLabels(
      *aba.labels.Find("phones"), aba.audio.sample_rate, aba.audio.samples.size());
  const double p_sample = std::erfc(std::pow(10.0, 14.0 / 20) / std::sqrt(2.0));
  const double p_seed = 1 - std::pow(1 - p_sample, double(aba.audio.samples.size()));
  const double expected = 2000 * p_seed;
  const double sd = std::sqrt(2000 * p_seed * (1 - p_seed));
  for (double snr : {-24.0, -18.0}) {
    int clipped = 0;
    for (std::uint64_t seed = 1; seed <= 2000; ++seed) {
      stimuli::MixOptions options;
      options.snr_db = snr;
      try {
        const stimuli::Mix mix = stimuli::MixAtSnr(
            aba.audio, active, stimuli::WhiteNoise(aba.audio.samples.size(), seed), options);
        EXPECT_LT(mix.peak_dbfs, 0.0);
        EXPECT_NEAR(mix.quantised_snr_db, snr, kSnrToleranceDb);
      } catch (const core::InputError&) {
        ++clipped;
      }
    }
    if (snr == -24.0) {
      // Noise alone gives the lower bound; the speech's own peaks at most double the rate.
      EXPECT_GE(clipped, expected - 3 * sd);
      EXPECT_LE(clipped, 2 * expected + 3 * sd);
    } else {
      EXPECT_EQ(clipped, 0);
    }
  }
}

}  // namespace
}  // namespace plavis::speaker
