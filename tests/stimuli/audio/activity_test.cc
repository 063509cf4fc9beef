#include "stimuli/audio/activity.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace plavis::stimuli {
namespace {

TEST(Activity, SilenceLabels) {
  for (const char* label : {"", " ", "_", "#", "sil", "SIL", "<p:>", "sp", " sp "}) {
    EXPECT_TRUE(IsSilenceLabel(label)) << label;
  }
  for (const char* label : {"a", "a~", "spa", "<p>"}) EXPECT_FALSE(IsSilenceLabel(label)) << label;
}

TEST(Activity, FromLabels) {
  corpora::Tier tier{"phones",
                     true,
                     0,
                     1.0,
                     {{0, 0.2, ""},
                      {0.2, 0.35, "a"},
                      {0.35, 0.4, "b"},
                      {0.4, 0.6, "sil"},
                      {0.6, 0.70004, "a"},
                      {0.70004, 1.0, "sp"}}};
  // At 10 kHz: [2000, 3500) + [3500, 4000) merged; [6000, round(7000.4) = 7000).
  const std::vector<Segment> segments = ActiveFromLabels(tier, 10000, 10000);
  ASSERT_EQ(segments.size(), 2u);
  EXPECT_EQ(segments[0], (Segment{2000, 4000}));
  EXPECT_EQ(segments[1], (Segment{6000, 7000}));
  // Clipped to the signal's length.
  EXPECT_EQ(ActiveFromLabels(tier, 10000, 6500).back(), (Segment{6000, 6500}));
  tier.is_interval = false;
  EXPECT_THROW(ActiveFromLabels(tier, 10000, 10000), core::InputError);
}

TEST(Activity, EnergyDetector) {
  // 10 kHz: frames of 100 samples. A sine (mean power 0.5) on [3000, 5000), a tone 30 dB
  // below it on [8000, 8500) (amplitude 10^(-30/20)), one 40 dB below on [9000, 9500).
  Audio audio{10000, std::vector<float>(12000, 0.0f)};
  const auto tone = [&](int begin, int end, double amplitude) {
    for (int i = begin; i < end; ++i) audio.samples[i] = float(amplitude * std::sin(0.3 * i));
  };
  tone(3000, 5000, 1.0);
  tone(8000, 8500, std::pow(10.0, -30.0 / 20));
  tone(9000, 9500, std::pow(10.0, -40.0 / 20));
  const std::vector<Segment> segments = DetectActive(audio);
  // Active frames 30-49 and 80-84, each extended by the 200 ms (2000-sample) hangover.
  ASSERT_EQ(segments.size(), 2u);
  EXPECT_EQ(segments[0], (Segment{3000, 7000}));
  EXPECT_EQ(segments[1], (Segment{8000, 10500}));
  ActivityOptions no_hangover;
  no_hangover.hangover_s = 0;
  const std::vector<Segment> tight = DetectActive(audio, no_hangover);
  ASSERT_EQ(tight.size(), 2u);
  EXPECT_EQ(tight[1], (Segment{8000, 8500}));
  EXPECT_THROW(DetectActive(Audio{10000, std::vector<float>(100, 0.0f)}), core::InputError);
}

}  // namespace
}  // namespace plavis::stimuli
