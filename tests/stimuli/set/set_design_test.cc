#include "stimuli/set/set_design.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "core/error.h"
#include "stimuli/set/builder.h"

namespace plavis::stimuli {
namespace {

// A sample index over 22050 Hz through the envelope's frame arithmetic.
constexpr double kSampleTime_s = 1e-9;

const std::vector<std::string> kKnown = {"a", "i", "u", "a~", "e", "b", "d", "g", "v",
                                         "z", "Z", "R", "l",  "m", "n", "p", "S"};

TEST(Design, ExperimentOneHas186StimuliPerCondition) {
  // Thesis 5.4.1.1: 3 vowels × 10 consonants × 6 SNRs + 6 McGurk = 186 per visual condition.
  const StimulusDesign d = ParseDesign(ExperimentOneDesign(), "exp1", kKnown);
  const auto plan = PlanStimuli(d);
  ASSERT_EQ(plan.size(), 3u * 186u);
  std::map<std::string, int> per_condition;
  std::set<std::string> ids;
  int mcgurk = 0;
  for (const auto& s : plan) {
    ++per_condition[s.condition];
    ids.insert(s.id);
    if (s.mcgurk) {
      ++mcgurk;
      EXPECT_EQ(s.audio_consonant, "b");
      EXPECT_EQ(s.video_consonant, "g");
      EXPECT_EQ(s.vowel, "a");
    } else {
      EXPECT_EQ(s.audio_consonant, s.video_consonant);
    }
  }
  EXPECT_EQ(ids.size(), plan.size());  // unique file stems
  EXPECT_EQ(per_condition["nil"], 186);
  EXPECT_EQ(per_condition["natural"], 186);
  EXPECT_EQ(per_condition["plf"], 186);
  EXPECT_EQ(mcgurk, 3 * 6);
  EXPECT_EQ(plan.front().id, "nil_aba_snr-24");
  EXPECT_EQ(plan[5].id, "nil_aba_snr+06");
}

TEST(Design, NoiseIsSharedAcrossConditionsAndDiffersAcrossSnrs) {
  const StimulusDesign d = ParseDesign(ExperimentOneDesign(), "exp1", kKnown);
  const auto plan = PlanStimuli(d);
  std::map<std::string, std::uint64_t> seed_of;  // by audio key (id without the condition)
  std::set<std::uint64_t> distinct;
  for (const auto& s : plan) {
    const std::string key = s.id.substr(s.condition.size() + 1);
    auto [it, inserted] = seed_of.emplace(key, s.noise_seed);
    if (!inserted) {
      EXPECT_EQ(it->second, s.noise_seed) << s.id;
    }
    distinct.insert(s.noise_seed);
  }
  EXPECT_EQ(distinct.size(), 186u);
}

TEST(Design, AsynchronySweep) {
  core::Json j = {{"mcgurk_asynchrony_ms", {-30, 0, 170}}, {"snr_db", {0, 6}}};
  const auto plan = PlanStimuli(ParseDesign(j, "d", kKnown));
  // Per condition: 30 tokens × 2 SNRs + 3 asynchronies × 2 SNRs.
  EXPECT_EQ(plan.size(), 3u * (60u + 6u));
  int late = 0;
  for (const auto& s : plan)
    if (s.mcgurk && s.asynchrony_ms == 170) {
      ++late;
      EXPECT_NE(s.id.find("_async+170_"), std::string::npos) << s.id;
    }
  EXPECT_EQ(late, 3 * 2);
}

TEST(Design, FileNamesFollowTheDocumentedTags) {
  // docs/STIMULI.md "File names": signed SNR tags (%+03d, one decimal when not whole), the
  // asynchrony tag only in a sweep (%+04.0f).
  core::Json j = {{"vowels", {"a"}},
                  {"consonants", {"b"}},
                  {"snr_db", {-6, 0, 2.5}},
                  {"conditions", {"nil"}},
                  {"mcgurk_asynchrony_ms", {-30, 170}}};
  std::set<std::string> ids;
  for (const auto& s : PlanStimuli(ParseDesign(j, "d", kKnown))) ids.insert(s.id);
  const std::set<std::string> expected = {"nil_aba_snr-06",
                                          "nil_aba_snr+00",
                                          "nil_aba_snr+2.5",
                                          "nil_mcgurk-Aaba-Vaga_async-030_snr-06",
                                          "nil_mcgurk-Aaba-Vaga_async-030_snr+00",
                                          "nil_mcgurk-Aaba-Vaga_async-030_snr+2.5",
                                          "nil_mcgurk-Aaba-Vaga_async+170_snr-06",
                                          "nil_mcgurk-Aaba-Vaga_async+170_snr+00",
                                          "nil_mcgurk-Aaba-Vaga_async+170_snr+2.5"};
  EXPECT_EQ(ids, expected);
}

TEST(Design, ValuesWithTheSameFileNameAreRefused) {
  // 2.46 and 2.5 dB both print as "+2.5": one file, one noise for two stimuli.
  core::Json j = {{"snr_db", {2.46, 2.5}}};
  try {
    PlanStimuli(ParseDesign(j, "d", kKnown));
    ADD_FAILURE() << "two SNRs with the same tag were accepted";
  } catch (const core::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("same file name 'nil_aba_snr+2.5'"), std::string::npos) << what;
    EXPECT_NE(what.find("SNR 2.46 and 2.5 dB"), std::string::npos) << what;
  }
  // 12.2 and 12.4 ms both print as "+012".
  j = {{"mcgurk_asynchrony_ms", {12.2, 12.4}}};
  EXPECT_THROW(PlanStimuli(ParseDesign(j, "d", kKnown)), core::InputError);
}

TEST(Design, ExperimentTwo) {
  const StimulusDesign d = ParseDesign(ExperimentTwoDesign(), "exp2", kKnown);
  EXPECT_EQ(PlanStimuli(d).size(), 30u * 3u);  // no McGurk, SNR {-24, -18, 0}
}

TEST(Design, BadInputNamesTheKey) {
  auto message = [](const core::Json& j) {
    try {
      ParseDesign(j, "d.json", kKnown);
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({{"snr_db", {-24, 61}}}).find("outside [-60, +60]"), std::string::npos);
  EXPECT_NE(message({{"consonants", {"b", "q"}}}).find("unknown consonant 'q'"), std::string::npos);
  EXPECT_NE(message({{"colour", 1}}).find("d.json: 'colour': unknown key"), std::string::npos);
  EXPECT_NE(message({{"containers", {"avi"}}}).find("expected mp4 or webm"), std::string::npos);
  EXPECT_NE(message({{"conditions", {{{"name", "tex_lin"}}}}}).find("needs 'trajectories'"),
            std::string::npos);
  EXPECT_NE(message({{"mcgurk", {{{"audio", "abi"}, {"video", "aga"}}}}}).find("VCV"),
            std::string::npos);
  EXPECT_NE(message({{"noise", {{"level_dbfs", 3}}}}).find("below 0 dBFS"), std::string::npos);
}

TEST(Design, OptionsAreParsedIntoTheirEnums) {
  const StimulusDesign defaults = ParseDesign(core::Json::object(), "d.json", kKnown);
  EXPECT_EQ(defaults.noise.kind, NoiseKind::kWhite);
  EXPECT_EQ(defaults.noise.level_policy, LevelPolicy::kSpeechConstant);
  EXPECT_EQ(defaults.containers, std::vector<Container>{Container::kMp4});
  const core::Json j = core::Json::parse(R"({"noise": {"kind": "speech-shaped",
      "level_policy": "mixture"}, "containers": ["webm", "mp4"]})");
  const StimulusDesign d = ParseDesign(j, "d.json", kKnown);
  EXPECT_EQ(d.noise.kind, NoiseKind::kSpeechShaped);
  EXPECT_EQ(d.noise.level_policy, LevelPolicy::kMixtureConstant);
  EXPECT_EQ(d.containers, (std::vector<Container>{Container::kWebm, Container::kMp4}));
  EXPECT_EQ(
      ParseDesign(core::Json::parse(R"({"noise": {"level_policy": "noise"}})"), "d.json", kKnown)
          .noise.level_policy,
      LevelPolicy::kNoiseConstant);
  // Written back with the names of the design file, in the design's order.
  const core::Json back = DesignToJson(d);
  EXPECT_EQ(back["noise"]["kind"], "speech-shaped");
  EXPECT_EQ(back["noise"]["level_policy"], "mixture");
  EXPECT_EQ(back["containers"], core::Json::parse(R"(["webm", "mp4"])"));
  EXPECT_EQ(DesignToJson(defaults)["noise"]["kind"], "white");
  EXPECT_EQ(DesignToJson(defaults)["noise"]["level_policy"], "speech");
  EXPECT_EQ(DesignToJson(defaults)["containers"], core::Json::parse(R"(["mp4"])"));
}

TEST(Design, BadOptionsNameTheirField) {
  auto message = [](const char* json) {
    try {
      ParseDesign(core::Json::parse(json), "d.json", kKnown);
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(R"({"noise": {"kind": "pink"}})"),
            "d.json: 'noise.kind': expected white or speech-shaped");
  EXPECT_EQ(message(R"({"noise": {"level_policy": "speech-constant"}})"),
            "d.json: 'noise.level_policy': expected speech, noise or mixture (the level held "
            "constant)");
  EXPECT_EQ(message(R"({"containers": ["mp4", "avi"]})"),
            "d.json: 'containers': expected mp4 or webm, got avi");
  EXPECT_EQ(message(R"({"containers": []})"), "d.json: 'containers': expected mp4 and/or webm");
  // The containers are checked after the vowels, as before they were parsed into enums.
  EXPECT_EQ(message(R"({"containers": ["avi"], "vowels": ["q"]})"),
            "d.json: 'vowels': unknown vowel 'q' (SAMPA)");
}

TEST(Design, QuickVariantOfExperimentOne) {
  // `plavis stimuli build --quick`: a × {b, g} × {−6, +6} dB + the McGurk pair × {−6, +6} dB in
  // each of the three conditions, 3 × 6 stimuli, named as docs/STIMULI.md says.
  const StimulusDesign full = ParseDesign(ExperimentOneDesign(), "exp1", kKnown);
  const StimulusDesign d = QuickDesign(full);
  EXPECT_EQ(d.name, full.name + " (quick)");
  std::vector<std::string> ids;
  for (const auto& s : PlanStimuli(d)) ids.push_back(s.id);
  std::vector<std::string> expected;
  for (const std::string c : {"nil", "natural", "plf"})
    for (const std::string stem : {"aba_snr-06", "aba_snr+06", "aga_snr-06", "aga_snr+06",
                                   "mcgurk-Aaba-Vaga_snr-06", "mcgurk-Aaba-Vaga_snr+06"})
      expected.push_back(c + "_" + stem);
  EXPECT_EQ(ids, expected);
  // The rest of the design is kept.
  EXPECT_EQ(DesignToJson(d)["noise"], DesignToJson(full)["noise"]);
  EXPECT_EQ(DesignToJson(d)["containers"], DesignToJson(full)["containers"]);
  EXPECT_EQ(d.crossfade_token, "aba");
}

TEST(Design, SplitVcvTakesMultiCharacterSymbols) {
  const VcvParts p = SplitVcv("a~ba~", kKnown);
  EXPECT_EQ(p.vowel, "a~");
  EXPECT_EQ(p.consonant, "b");
  EXPECT_EQ(SplitVcv("uZu", kKnown).consonant, "Z");
  EXPECT_THROW(SplitVcv("axa", kKnown), core::InputError);
}

TEST(Landmarks, FromLabels) {
  corpora::TextGrid tg;
  tg.xmin = 0;
  tg.xmax = 0.7;
  corpora::Tier tier;
  tier.name = "phones";
  tier.intervals = {
      {0, 0.1, ""}, {0.1, 0.3, "a"}, {0.3, 0.38, "b"}, {0.38, 0.6, "a"}, {0.6, 0.7, ""}};
  tg.tiers.push_back(tier);
  const VcvLandmarks l = LandmarksFromLabels(tg, "aba");
  EXPECT_DOUBLE_EQ(l.first_vowel_onset_s, 0.1);
  EXPECT_DOUBLE_EQ(l.release_s, 0.38);
  tg.tiers[0].intervals.pop_back();
  tg.tiers[0].intervals.push_back({0.6, 0.7, "b"});
  EXPECT_THROW(LandmarksFromLabels(tg, "aba"), core::InputError);
}

TEST(Landmarks, FromEnvelopeOfTwoToneBursts) {
  // Tone bursts on [0.1, 0.3] and [0.4, 0.6] s. A 10 ms window reaches half the burst's RMS
  // when a quarter of it covers the burst, i.e. when it starts at 0.4 − 7.5 ms; with a 110-sample
  // hop the first such start is 8690 samples, whose centre is (8690 + 110) / 22050 = 0.39909 s.
  Audio a;
  a.sample_rate = 22050;
  a.samples.assign(22050 * 7 / 10, 0.0f);
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    const double t = double(i) / a.sample_rate;
    if ((t >= 0.1 && t < 0.3) || (t >= 0.4 && t < 0.6))
      a.samples[i] = static_cast<float>(0.5 * std::sin(2 * M_PI * 200 * t));
  }
  const VcvLandmarks l = LandmarksFromEnvelope(a);
  EXPECT_NEAR(l.release_s, 8800.0 / 22050, kSampleTime_s);
  EXPECT_NEAR(l.first_vowel_onset_s, 2200.0 / 22050, kSampleTime_s);  // the same rule at 0.1 s
}

}  // namespace
}  // namespace plavis::stimuli
