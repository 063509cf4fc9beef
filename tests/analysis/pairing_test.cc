#include "analysis/pairing.h"

#include <gtest/gtest.h>

#include "analysis/comparison.h"
#include "analysis/participant_trials.h"
#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::analysis {
namespace {

using plavis::testing::kFewRoundings;

FeatureTable French() {
  return FeatureTable::Read(testing::TestData("../../corpora/data/consonants-fr.tsv").string());
}

const char* kHeader =
    "participant\tsession\ttrial\tcondition\tvowel\taudio_consonant\tvideo_consonant\tsnr_db\t"
    "response\n";

std::string Row(const std::string& p, const std::string& session, int trial,
                const std::string& condition, const std::string& audio, const std::string& video,
                const std::string& snr, const std::string& response) {
  return p + "\t" + session + "\t" + std::to_string(trial) + "\t" + condition + "\ta\t" + audio +
         "\t" + video + "\t" + snr + "\t" + response + "\n";
}

// A log worked by hand (nil in session 1, plf in session 2: pairs ignore the session):
//   P1 b -6: nil right, plf wrong → b        P1 d -6: nil wrong, plf right → c
//   P2 b -6: both right → a                  P2 d -6: nil only → unpaired in nil
//   P3 m 0: nil right, wrong, right; plf wrong, wrong → (right, wrong) b, (wrong, wrong) d,
//           and the third nil presentation is unpaired
//   P1 McGurk (audio b, video g) -6: nil answered b, plf answered d
std::string Log() {
  return std::string(kHeader) + Row("P1", "1", 1, "nil", "b", "b", "-6", "b") +
         Row("P1", "1", 2, "nil", "d", "d", "-6", "g") +
         Row("P1", "1", 3, "nil", "b", "g", "-6", "b") +
         Row("P1", "2", 1, "plf", "d", "d", "-6", "d") +
         Row("P1", "2", 2, "plf", "b", "b", "-6", "m") +
         Row("P1", "2", 3, "plf", "b", "g", "-6", "d") +
         Row("P2", "1", 1, "nil", "b", "b", "-6", "b") +
         Row("P2", "1", 2, "nil", "d", "d", "-6", "d") +
         Row("P2", "2", 1, "plf", "b", "b", "-6", "b") +
         Row("P3", "1", 1, "nil", "m", "m", "0", "m") +
         Row("P3", "1", 2, "plf", "m", "m", "0", "n") +
         Row("P3", "1", 3, "nil", "m", "m", "0", "n") +
         Row("P3", "1", 4, "plf", "m", "m", "0", "b") +
         Row("P3", "1", 5, "nil", "m", "m", "0", "m");
}

LogCube Read(const testing::TempDir& dir, const TrialSelection& selection = {}) {
  testing::WriteText(dir / "log.tsv", Log());
  LogOptions options;
  options.quiet = true;
  options.selection = selection;
  return ReadResponseLog((dir / "log.tsv").string(), French(), options);
}

void ExpectTable(const PairedTable& t, double a, double b, double c, double d, double ua,
                 double ub) {
  EXPECT_EQ(t.a, a);
  EXPECT_EQ(t.b, b);
  EXPECT_EQ(t.c, c);
  EXPECT_EQ(t.d, d);
  EXPECT_EQ(t.unpaired_a, ua);
  EXPECT_EQ(t.unpaired_b, ub);
}

TEST(PairConditions, PairsRepetitionsInLogOrderAndCountsTheUnpaired) {
  testing::TempDir dir;
  const LogCube cube = Read(dir);
  const auto pooled = PairConditions(cube, "nil", "plf", {});
  ASSERT_EQ(pooled.size(), 1u);
  ExpectTable(pooled[0].table, 1, 2, 1, 1, 2, 0);
  // McNemar(b = 2, c = 1): chi2 = (2 - 1)² / 3; exact p = 2 P(X ≤ 1), X ~ Bin(3, ½) = 2 · 4/8.
  ASSERT_TRUE(pooled[0].test.chi2);
  EXPECT_DOUBLE_EQ(*pooled[0].test.chi2, 1.0 / 3);
  EXPECT_DOUBLE_EQ(pooled[0].test.p_exact, 1.0);

  PairingOptions by_snr;
  by_snr.by = {"snr_db"};
  const auto snr = PairConditions(cube, "nil", "plf", by_snr);
  ASSERT_EQ(snr.size(), 2u);
  EXPECT_EQ(snr[0].values, std::vector<std::string>{"-6"});
  ExpectTable(snr[0].table, 1, 1, 1, 0, 1, 0);
  EXPECT_EQ(snr[1].values, std::vector<std::string>{"0"});
  ExpectTable(snr[1].table, 0, 1, 0, 1, 1, 0);

  // Reversing the conditions swaps b and c and the unpaired counts.
  ExpectTable(PairConditions(cube, "plf", "nil", {})[0].table, 1, 1, 2, 1, 0, 2);

  PairingOptions by_participant;
  by_participant.by = {"participant"};
  const auto participants = PairConditions(cube, "nil", "plf", by_participant);
  ASSERT_EQ(participants.size(), 3u);
  ExpectTable(participants[0].table, 0, 1, 1, 0, 0, 0);  // P1
  ExpectTable(participants[1].table, 1, 0, 0, 0, 1, 0);  // P2
  ExpectTable(participants[2].table, 0, 1, 0, 1, 1, 0);  // P3
}

TEST(PairConditions, McGurkTrialsAndTheSelection) {
  testing::TempDir dir;
  PairingOptions mcgurk;
  mcgurk.trials = PairedTrials::kMcGurk;
  // Only the McGurk pair: nil answered b (the audio), plf answered d.
  ExpectTable(PairConditions(Read(dir), "nil", "plf", mcgurk)[0].table, 0, 1, 0, 0, 0, 0);
  // With the incongruent trials in the selection, the McGurk pair joins the others...
  TrialSelection all;
  all.include_incongruent = true;
  ExpectTable(PairConditions(Read(dir, all), "nil", "plf", {})[0].table, 1, 3, 1, 1, 2, 0);
  // ... and with the video consonant as the stimulus, neither b nor d is its g: a d pair.
  all.stimulus = StimulusSide::kVideo;
  ExpectTable(PairConditions(Read(dir, all), "nil", "plf", {})[0].table, 1, 2, 1, 2, 2, 0);
}

TEST(PairConditions, BadRequestsNameWhatIsWrong) {
  testing::TempDir dir;
  const LogCube cube = Read(dir);
  try {
    PairConditions(cube, "nil", "natural", {});
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(
        std::string(e.what()),
        (dir / "log.tsv").string() + ": no condition 'natural' in the log (conditions: nil, plf)");
  }
  EXPECT_THROW(PairConditions(cube, "nil", "nil", {}), core::InputError);
  PairingOptions by_session;
  by_session.by = {"session"};
  try {
    PairConditions(cube, "nil", "plf", by_session);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--by: cannot split pairs by 'session'"),
              std::string::npos)
        << e.what();
  }
}

TEST(CompareJson, HolmOverTheTestsOfOneComparison) {
  testing::TempDir dir;
  CompareOptions options;
  options.a = "nil";
  options.b = "plf";
  options.pairing.by = {"snr_db"};
  const core::Json j = CompareJson(Read(dir), options);
  ASSERT_EQ(j["tests"].size(), 2u);
  EXPECT_EQ(j["tests"][0]["snr_db"], -6.0);  // a number
  // -6 dB: b = c = 1, chi2 = 0, p = 1; 0 dB: b = 1, c = 0, chi2 = 1, p = 0.3173 (upper χ²(1)
  // tail at 1 = erfc(1/√2)). Holm: min(1, 2 × 0.3173) and max(that, 1 × 1).
  const double p1 = std::erfc(1 / std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(j["tests"][0]["chi2"].get<double>(), 0.0);
  EXPECT_NEAR(j["tests"][1]["p"].get<double>(), p1, kFewRoundings);
  EXPECT_NEAR(j["tests"][1]["p_holm"].get<double>(), 2 * p1, kFewRoundings);
  EXPECT_DOUBLE_EQ(j["tests"][0]["p_holm"].get<double>(), 1.0);
  // Exact: Bin(2, ½) two-sided at 1 gives 1; Bin(1, ½) at 0 gives 1.
  EXPECT_DOUBLE_EQ(j["tests"][1]["p_exact"].get<double>(), 1.0);
  EXPECT_EQ(j["selection"]["include_incongruent"], false);
}

TEST(ParticipantTrials, KeepsEveryPresentationInOrder) {
  ParticipantTrials t;
  const auto s0 = t.AddSlot({});
  const auto s1 = t.AddSlot({});
  const auto p = t.AddParticipant("P1");
  for (const int r : {3, 0, 7, 254, 9}) t.Add(p, s1, r);  // the fourth goes past the inline 3
  t.Add(p, s0, 1);
  EXPECT_EQ(t.Of(p, s0).size(), 1);
  EXPECT_EQ(t.Of(p, s0)[0], 1);
  const auto r = t.Of(p, s1);
  ASSERT_EQ(r.size(), 5);
  EXPECT_EQ(r[0], 3);
  EXPECT_EQ(r[1], 0);
  EXPECT_EQ(r[2], 7);
  EXPECT_EQ(r[3], 254);
  EXPECT_EQ(r[4], 9);
  EXPECT_TRUE(t.Of(t.AddParticipant("P2"), s1).empty());
  EXPECT_THROW(t.Add(p, s0, 255), core::InputError);
}

}  // namespace
}  // namespace plavis::analysis
