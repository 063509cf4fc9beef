#include "experiment/design/experiment_design.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::experiment {
namespace {

using core::Json;
using testing::TempDir;
using testing::WriteText;

/// A manifest of `per_condition` stimuli per condition (nil, natural, plf), files
/// "<cond>/<cond>_a<c>a.mp4" with consonants b, d, g, ... and SNR −6 dB.
void WriteManifest(const std::filesystem::path& dir, int per_condition) {
  const char* consonants[] = {"b", "d", "g", "v", "z", "Z", "R", "l", "m", "n"};
  Json files = Json::array();
  for (const char* cond : {"nil", "natural", "plf"}) {
    for (int i = 0; i < per_condition; ++i) {
      const std::string c = consonants[i];
      for (const char* container : {"mp4", "webm"}) {
        files.push_back({{"file", std::string(cond) + "/" + cond + "_a" + c + "a." + container},
                         {"id", std::string(cond) + "_a" + c + "a"},
                         {"condition", cond},
                         {"container", container},
                         {"vowel", "a"},
                         {"audio_consonant", c},
                         {"video_consonant", c},
                         {"snr_db", -6}});
      }
    }
  }
  std::filesystem::create_directories(dir);
  WriteText(dir / "manifest.json", Json{{"files", files}}.dump());
}

Json ThreeSessions(const std::string& order, int practice) {
  Json j = ExperimentOneJson();
  j["order"] = order;
  for (auto& s : j["sessions"]) {
    s["practice"] = practice;
    s.erase("pre_video");
  }
  return j;
}

TEST(ExperimentDesign, ParsesExperimentOne) {
  const ExperimentDesign d = ParseExperimentDesign(ExperimentOneJson(), "x");
  ASSERT_EQ(d.responses.size(), 10u);
  EXPECT_EQ(d.responses[5].label, "Z");
  EXPECT_EQ(d.responses[5].key, "j");
  // French letters on the buttons (thesis 5.3: « j » for /Z/, « r » for /R/), codes in the log.
  std::vector<std::string> texts;
  for (const auto& r : d.responses) texts.push_back(r.text);
  EXPECT_EQ(texts, (std::vector<std::string>{"b", "d", "g", "v", "z", "j", "r", "l", "m", "n"}));
  ASSERT_EQ(d.sessions.size(), 3u);
  EXPECT_EQ(d.sessions[2].pre_video, "crossfade-natural-plf.mp4");
  EXPECT_EQ(d.sessions[2].warning, "warning_plf");
  EXPECT_EQ(d.seed, 20050704u);
  EXPECT_EQ(*d.ButtonOf("R"), 6);
  EXPECT_FALSE(d.ButtonOf("x"));
  // Round trip.
  const ExperimentDesign again = ParseExperimentDesign(ExperimentDesignToJson(d), "y");
  EXPECT_EQ(ExperimentDesignToJson(again), ExperimentDesignToJson(d));
}

TEST(ExperimentDesign, ShippedExamplesParse) {
  // experiment/examples: the thesis's experiment I (3 sessions nil, natural, plf, the
  // cross-fade before plf) and experiment II (one session mixing conditions, with breaks).
  const std::filesystem::path dir =
      std::filesystem::path(PLAVIS_TEST_DATA_DIR) / ".." / ".." / "experiment" / "examples";
  const ExperimentDesign one = ReadExperimentDesign(dir / "experiment-I.json");
  ASSERT_EQ(one.sessions.size(), 3u);
  EXPECT_EQ(one.sessions[0].conditions, std::vector<std::string>{"nil"});
  EXPECT_EQ(one.sessions[2].pre_video, "crossfade-natural-plf.mp4");
  ASSERT_EQ(one.responses.size(), 10u);
  EXPECT_EQ(one.responses[5].label, "Z");
  EXPECT_EQ(one.responses[5].text, "j");
  EXPECT_EQ(one.responses[6].label, "R");
  EXPECT_EQ(one.responses[6].text, "r");
  // The shipped file is what `plavis experiment init` writes for experiment I.
  EXPECT_EQ(ExperimentDesignToJson(one),
            ExperimentDesignToJson(ParseExperimentDesign(ExperimentOneJson(), "x")));
  const ExperimentDesign two = ReadExperimentDesign(dir / "experiment-II.json");
  ASSERT_EQ(two.sessions.size(), 1u);
  EXPECT_EQ(two.sessions[0].conditions.size(), 2u);
  EXPECT_GT(two.break_every, 0);
  ASSERT_EQ(two.responses.size(), 10u);
  EXPECT_EQ(two.responses[5].text, "j");
  EXPECT_EQ(ExperimentTwoJson()["responses"], ExperimentOneJson()["responses"]);
}

TEST(ExperimentDesign, ButtonTextDefaultsToTheLabel) {
  // A design written before buttons had texts still loads; its buttons show their labels.
  Json j = ExperimentOneJson();
  for (auto& r : j["responses"]) r.erase("text");
  const ExperimentDesign d = ParseExperimentDesign(j, "old.json");
  EXPECT_EQ(d.responses[5].label, "Z");
  EXPECT_EQ(d.responses[5].text, "Z");
  EXPECT_EQ(ExperimentDesignToJson(d)["responses"][5],
            (Json{{"label", "Z"}, {"key", "j"}, {"text", "Z"}}));
  // A text of its own, on one button only.
  j["responses"][6]["text"] = "r";
  const ExperimentDesign mixed = ParseExperimentDesign(j, "mixed.json");
  EXPECT_EQ(mixed.responses[6].text, "r");
  EXPECT_EQ(mixed.responses[5].text, "Z");
}

TEST(ExperimentDesign, ErrorsNameTheKey) {
  auto message = [](const Json& j) {
    try {
      ParseExperimentDesign(j, "exp.json");
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  Json j = ExperimentOneJson();
  j["sessions"][1]["practice"] = -1;
  EXPECT_EQ(message(j),
            "exp.json: 'sessions[1].practice': expected an integer in 0 … 1000, got -1");
  j = ExperimentOneJson();
  j["sesions"] = 1;
  EXPECT_NE(message(j).find("'sesions': unknown key"), std::string::npos) << message(j);
  j = ExperimentOneJson();
  j["order"] = "random";
  EXPECT_EQ(message(j),
            "exp.json: 'order': expected \"fixed\", \"latin_square\", \"williams\" or "
            "\"permutations\", got \"random\"");
  j = ExperimentOneJson();
  j["responses"][3]["label"] = "b";
  EXPECT_EQ(message(j), "exp.json: 'responses[3].label': duplicate label \"b\"");
  j = ExperimentOneJson();
  j["responses"][0].erase("key");
  EXPECT_EQ(message(j), "exp.json: 'responses[0].key': missing");
  j = ExperimentOneJson();
  j["responses"][2]["text"] = "";
  EXPECT_EQ(message(j), "exp.json: 'responses[2].text': expected a non-empty string");
  j = ExperimentOneJson();
  j["responses"][5]["text"] = 7;
  EXPECT_EQ(message(j), "exp.json: 'responses[5].text': expected a string, got number");
  j = ExperimentOneJson();
  j["responses"][6]["text"] = "b";  // /R/ shown as « b », like /b/
  EXPECT_EQ(message(j), "exp.json: 'responses[6].text': two buttons would show \"b\"");
  j = ExperimentOneJson();
  for (auto& r : j["responses"]) r.erase("text");
  j["responses"][0]["text"] = "Z";  // /b/ shown as « Z », the label /Z/ shows by default
  EXPECT_EQ(message(j), "exp.json: 'responses[5].label': two buttons would show \"Z\"");
  j = ExperimentOneJson();
  j["responses"][0]["colour"] = "red";
  EXPECT_NE(message(j).find("'responses[0].colour': unknown key (known: key, label, text)"),
            std::string::npos)
      << message(j);
  j = ExperimentOneJson();
  j["break_every"] = "10";
  EXPECT_EQ(message(j), "exp.json: 'break_every': expected an integer, got string");
}

TEST(ExperimentDesign, LatinSquareOfThreeSessionsGivesTheThreeRotations) {
  const ExperimentDesign d = ParseExperimentDesign(ThreeSessions("latin_square", 0), "x");
  EXPECT_EQ(SessionOrderFor(d, 1), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(SessionOrderFor(d, 2), (std::vector<int>{1, 2, 0}));
  EXPECT_EQ(SessionOrderFor(d, 3), (std::vector<int>{2, 0, 1}));
  EXPECT_EQ(SessionOrderFor(d, 4), (std::vector<int>{0, 1, 2}));
  const ExperimentDesign f = ParseExperimentDesign(ThreeSessions("fixed", 0), "x");
  EXPECT_EQ(SessionOrderFor(f, 2), (std::vector<int>{0, 1, 2}));
}

/// Over `orders`, how often session a comes right before session b, and how often session s is
/// at position p: counted here, apart from the code that draws the orders.
struct Balance {
  std::map<std::pair<int, int>, int> follows;
  std::map<std::pair<int, int>, int> at;
};
Balance Count(const std::vector<std::vector<int>>& orders) {
  Balance b;
  for (const auto& o : orders) {
    for (std::size_t p = 0; p < o.size(); ++p) ++b.at[{o[p], static_cast<int>(p)}];
    for (std::size_t p = 0; p + 1 < o.size(); ++p) ++b.follows[{o[p], o[p + 1]}];
  }
  return b;
}

TEST(ExperimentDesign, WilliamsOfThreeSessionsIsTheSixOrdersWrittenOutByHand) {
  const ExperimentDesign d = ParseExperimentDesign(ThreeSessions("williams", 0), "x");
  // The square 012 / 120 / 201 (first row 0, 1, n − 1) and, n being odd, its mirror images.
  const std::vector<std::vector<int>> expected = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1},
                                                  {2, 1, 0}, {0, 2, 1}, {1, 0, 2}};
  std::vector<std::vector<int>> drawn;
  for (int k = 1; k <= 6; ++k) drawn.push_back(SessionOrderFor(d, k));
  EXPECT_EQ(drawn, expected);
  EXPECT_EQ(SessionOrderFor(d, 7), expected[0]);  // the design repeats every 6 participants
  EXPECT_EQ(ExperimentDesignToJson(d)["order"], "williams");
  // nil → natural is no longer always together: each ordered pair twice, each session twice
  // at each position (the cyclic Latin square has nil right before natural in all 3 orders).
  const Balance b = Count(expected);
  for (int a = 0; a < 3; ++a) {
    for (int c = 0; c < 3; ++c) {
      if (a != c) {
        EXPECT_EQ(b.follows.at({a, c}), 2) << a << "→" << c;
      }
    }
  }
  for (int s = 0; s < 3; ++s) {
    for (int p = 0; p < 3; ++p) EXPECT_EQ(b.at.at({s, p}), 2);
  }
}

TEST(ExperimentDesign, WilliamsOfFourSessionsHasEachPairOnce) {
  // First row 0 1 3 2, then +1, +2, +3 mod 4: written out by hand.
  const std::vector<std::vector<int>> expected = {
      {0, 1, 3, 2}, {1, 2, 0, 3}, {2, 3, 1, 0}, {3, 0, 2, 1}};
  EXPECT_EQ(WilliamsOrders(4), expected);
  const Balance b = Count(expected);
  EXPECT_EQ(b.follows.size(), 12u);                         // all 4 × 3 ordered pairs …
  for (const auto& [pair, n] : b.follows) EXPECT_EQ(n, 1);  // … once each
  // Five sessions: 10 orders, first row 0 1 4 2 3; each of the 20 ordered pairs twice.
  const std::vector<std::vector<int>> five = WilliamsOrders(5);
  ASSERT_EQ(five.size(), 10u);
  EXPECT_EQ(five[0], (std::vector<int>{0, 1, 4, 2, 3}));
  EXPECT_EQ(five[1], (std::vector<int>{1, 2, 0, 3, 4}));
  EXPECT_EQ(five[5], (std::vector<int>{3, 2, 4, 1, 0}));
  const Balance b5 = Count(five);
  EXPECT_EQ(b5.follows.size(), 20u);
  for (const auto& [pair, n] : b5.follows) EXPECT_EQ(n, 2);
  for (const auto& [cell, n] : b5.at) EXPECT_EQ(n, 2);
  EXPECT_EQ(WilliamsOrders(1), (std::vector<std::vector<int>>{{0}, {0}}));
}

TEST(ExperimentDesign, PermutationsGoThroughEveryOrderLexicographically) {
  const ExperimentDesign d = ParseExperimentDesign(ThreeSessions("permutations", 0), "x");
  const std::vector<std::vector<int>> expected = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                                  {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 1; k <= 6; ++k) EXPECT_EQ(SessionOrderFor(d, k), expected[k - 1]) << k;
  EXPECT_EQ(SessionOrderFor(d, 7), expected[0]);
  // More than 8 sessions (9! orders) is refused, naming the key.
  Json j = ThreeSessions("permutations", 0);
  while (j["sessions"].size() < 9) {
    Json s = j["sessions"][0];
    s["name"] = "s" + std::to_string(j["sessions"].size());
    j["sessions"].push_back(s);
  }
  try {
    ParseExperimentDesign(j, "exp.json");
    ADD_FAILURE() << "9 permuted sessions accepted";
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "exp.json: 'order': \"permutations\" of 9 sessions: at most 8 (8! orders)");
  }
}

TEST(ExperimentDesign, PlanHasPracticeThenEveryStimulusOnce) {
  TempDir dir;
  WriteManifest(dir / "set", 6);
  const StimulusSet set = ReadStimulusSet(dir / "set", "mp4");
  ASSERT_EQ(set.stimuli.size(), 18u);  // 3 conditions × 6, webm rows left out
  const ExperimentDesign d = ParseExperimentDesign(ThreeSessions("latin_square", 4), "x");
  const std::vector<PlannedTrial> plan = PlanParticipant(d, set, 2);
  ASSERT_EQ(plan.size(), 3u * (4 + 6));
  // Participant 2 of a Latin square: natural, plf, nil.
  const char* expected_sessions[] = {"natural", "plf", "nil"};
  for (int k = 0; k < 30; ++k) {
    const PlannedTrial& t = plan[k];
    EXPECT_EQ(t.position, k);
    EXPECT_EQ(t.block, k / 10);
    EXPECT_EQ(d.sessions[t.session_index].name, expected_sessions[k / 10]);
    EXPECT_EQ(t.trial, k % 10);
    EXPECT_EQ(t.practice, k % 10 < 4);
    EXPECT_EQ(t.stimulus.condition, expected_sessions[k / 10]);
    EXPECT_EQ(t.stimulus.file.substr(t.stimulus.file.size() - 4), ".mp4");
  }
  for (int b = 0; b < 3; ++b) {
    std::set<std::string> scored, practice;
    for (int k = 0; k < 10; ++k) (k < 4 ? practice : scored).insert(plan[b * 10 + k].stimulus.file);
    EXPECT_EQ(scored.size(), 6u);    // every stimulus once
    EXPECT_EQ(practice.size(), 4u);  // drawn without replacement
  }
  for (int k = 1; k < 30; ++k) EXPECT_NE(plan[k].stimulus.file, plan[k - 1].stimulus.file);
}

TEST(ExperimentDesign, BlocksSplitTheScoredTrials) {
  // Session 1 (nil): 2 practice + 6 scored in 3 blocks: scored trial u of 6 is in block
  // ⌊3u / 6⌋ = 0 0 1 1 2 2, practice in block 0; the next sessions (one block each) are
  // blocks 3 and 4.
  TempDir dir;
  WriteManifest(dir / "set", 6);
  const StimulusSet set = ReadStimulusSet(dir / "set", "mp4");
  Json j = ThreeSessions("fixed", 2);
  j["sessions"][0]["blocks"] = 3;
  const ExperimentDesign d = ParseExperimentDesign(j, "x");
  EXPECT_EQ(d.sessions[0].blocks, 3);
  const std::vector<PlannedTrial> plan = PlanParticipant(d, set, 1);
  ASSERT_EQ(plan.size(), 3u * 8u);
  const int expected[] = {0, 0, 0, 0, 1, 1, 2, 2};
  for (int k = 0; k < 8; ++k) EXPECT_EQ(plan[k].block, expected[k]) << k;
  for (int k = 8; k < 16; ++k) EXPECT_EQ(plan[k].block, 3) << k;
  for (int k = 16; k < 24; ++k) EXPECT_EQ(plan[k].block, 4) << k;
  j["sessions"][0]["blocks"] = 0;
  EXPECT_THROW(ParseExperimentDesign(j, "x"), core::InputError);
  // Round trip keeps it.
  EXPECT_EQ(ParseExperimentDesign(ExperimentDesignToJson(d), "y").sessions[0].blocks, 3);
}

TEST(ExperimentDesign, NoRepeatWithTwoStimuliAlternates) {
  // Two stimuli per condition and 5 practice trials: without identical neighbours the only
  // sequences are A B A B A | B A and B A B A B | A B.
  TempDir dir;
  WriteManifest(dir / "set", 2);
  const StimulusSet set = ReadStimulusSet(dir / "set", "mp4");
  const ExperimentDesign d = ParseExperimentDesign(ThreeSessions("fixed", 5), "x");
  for (int index = 1; index <= 20; ++index) {
    const std::vector<PlannedTrial> plan = PlanParticipant(d, set, index);
    ASSERT_EQ(plan.size(), 21u);
    for (int b = 0; b < 3; ++b) {
      const std::string a = plan[b * 7].stimulus.file, other = plan[b * 7 + 1].stimulus.file;
      ASSERT_NE(a, other);
      for (int k = 0; k < 7; ++k)
        EXPECT_EQ(plan[b * 7 + k].stimulus.file, k % 2 == 0 ? a : other) << index << " " << k;
    }
  }
}

TEST(ExperimentDesign, ImpossibleNoRepeatIsAnInputError) {
  TempDir dir;
  WriteManifest(dir / "set", 1);
  const StimulusSet set = ReadStimulusSet(dir / "set", "mp4");
  const ExperimentDesign d = ParseExperimentDesign(ThreeSessions("fixed", 1), "x");
  EXPECT_THROW(PlanParticipant(d, set, 1), core::InputError);
  Json j = ThreeSessions("fixed", 1);
  j["no_repeat_consecutive"] = false;
  EXPECT_EQ(PlanParticipant(ParseExperimentDesign(j, "x"), set, 1).size(), 6u);
}

TEST(ExperimentDesign, SameSeedSamePlanOtherIndexOtherPlan) {
  TempDir dir;
  WriteManifest(dir / "set", 10);
  const StimulusSet set = ReadStimulusSet(dir / "set", "mp4");
  const ExperimentDesign d = ParseExperimentDesign(ThreeSessions("fixed", 4), "x");
  auto files = [&](int index) {
    std::vector<std::string> out;
    for (const auto& t : PlanParticipant(d, set, index)) out.push_back(t.stimulus.file);
    return out;
  };
  EXPECT_EQ(files(3), files(3));
  EXPECT_NE(files(3), files(4));  // 10! orders per session: equal by chance with p < 1e-6
  EXPECT_NE(ParticipantSeed(20050704, 3), ParticipantSeed(20050704, 4));
  EXPECT_NE(ParticipantSeed(20050704, 3), ParticipantSeed(20050705, 3));
}

TEST(ExperimentDesign, ExperimentTwoMixesConditionsInOneSession) {
  TempDir dir;
  WriteManifest(dir / "set", 5);
  const StimulusSet set = ReadStimulusSet(dir / "set", "mp4");
  const ExperimentDesign d =
      ParseExperimentDesign(ExperimentTwoJson({"natural", "plf"}), "experiment II");
  ASSERT_EQ(d.sessions.size(), 1u);
  EXPECT_EQ(d.sessions[0].conditions, (std::vector<std::string>{"natural", "plf"}));
  EXPECT_EQ(d.break_every, 50);
  const std::vector<PlannedTrial> plan = PlanParticipant(d, set, 1);
  ASSERT_EQ(plan.size(), 4u + 10u);  // 4 practice + 5 natural + 5 plf, no nil
  std::map<std::string, int> per_condition;
  for (int k = 4; k < 14; ++k) ++per_condition[plan[k].stimulus.condition];
  EXPECT_EQ(per_condition, (std::map<std::string, int>{{"natural", 5}, {"plf", 5}}));
  EXPECT_EQ(plan[13].trial, 13);
  // Round trip keeps the list; both keys at once are refused.
  EXPECT_EQ(ExperimentDesignToJson(ParseExperimentDesign(ExperimentDesignToJson(d), "y")),
            ExperimentDesignToJson(d));
  Json j = ExperimentTwoJson();
  j["sessions"][0]["condition"] = "plf";
  EXPECT_THROW(ParseExperimentDesign(j, "x"), core::InputError);
  j = ExperimentTwoJson({"ground_truth", "tex_lin"});
  try {
    CheckDesignAgainstSet(ParseExperimentDesign(j, "e.json"), set, "e.json");
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'sessions[0].conditions[0]': no stimulus of condition "
                                         "\"ground_truth\""),
              std::string::npos)
        << e.what();
  }
}

TEST(ExperimentDesign, ManifestErrorsNameTheRow) {
  TempDir dir;
  std::filesystem::create_directories(dir / "set");
  WriteText(dir / "set" / "manifest.json",
            R"({"files": [{"file": "nil/a.mp4", "id": "a", "condition": "nil", "container": "mp4",
                "vowel": "a", "audio_consonant": "b", "video_consonant": "b", "snr_db": "x"}]})");
  try {
    ReadStimulusSet(dir / "set", "mp4");
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "set" / "manifest.json").string() +
                                         ": 'files[0].snr_db': expected a number of dB");
  }
  EXPECT_THROW(ReadStimulusSet(dir / "set", "webm"), core::InputError);  // no webm row
  EXPECT_THROW(ReadStimulusSet(dir / "nothing", "mp4"), core::InputError);
}

TEST(ExperimentDesign, CheckAgainstSetNamesMissingCondition) {
  TempDir dir;
  WriteManifest(dir / "set", 2);
  const StimulusSet set = ReadStimulusSet(dir / "set", "mp4");
  Json j = ThreeSessions("fixed", 0);
  j["sessions"][1]["condition"] = "ground_truth";
  try {
    CheckDesignAgainstSet(ParseExperimentDesign(j, "e.json"), set, "e.json");
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'sessions[1].condition': no stimulus of condition"),
              std::string::npos)
        << e.what();
  }
  j = ThreeSessions("fixed", 0);
  j["sessions"][2]["pre_video"] = "../../etc/passwd";
  EXPECT_THROW(CheckDesignAgainstSet(ParseExperimentDesign(j, "e.json"), set, "e.json"),
               core::InputError);
}

}  // namespace
}  // namespace plavis::experiment
