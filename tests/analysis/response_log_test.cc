#include "analysis/response_log.h"

#include <gtest/gtest.h>

#include "analysis/summary.h"
#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::analysis {
namespace {

FeatureTable French() {
  return FeatureTable::Read(testing::TestData("../../corpora/data/consonants-fr.tsv").string());
}

const char* kHeader =
    "participant\tsession\tblock\ttrial\tcondition\tstimulus\tvowel\taudio_consonant\t"
    "video_consonant\tsnr_db\tresponse\tcorrect\trt_ms\tpractice\tpresented_at\tanswered_at\n";

std::string Row(const std::string& p, int session, long long trial, const std::string& condition,
                const std::string& audio, const std::string& video, const std::string& snr,
                const std::string& response, int practice = 0, const std::string& rt = "800") {
  return p + "\t" + std::to_string(session) + "\t1\t" + std::to_string(trial) + "\t" + condition +
         "\tx\ta\t" + audio + "\t" + video + "\t" + snr + "\t" + response + "\t\t" + rt + "\t" +
         std::to_string(practice) + "\t\t\n";
}

LogCube Read(const testing::TempDir& dir, const std::string& text, const char* name = "log.tsv",
             const TrialSelection& selection = {}) {
  const auto path = dir / name;
  testing::WriteText(path, text);
  LogOptions options;
  options.quiet = true;
  options.selection = selection;
  return ReadResponseLog(path.string(), French(), options);
}

std::string ErrorOf(const testing::TempDir& dir, const std::string& text) {
  try {
    Read(dir, text);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "no error";
}

// Seven rows worked by hand: P1 in nil at -6 dB: b→b, b→d, d→d; P1 in plf at -6 dB: b→b;
// one practice row (excluded) and one McGurk row (audio b, video g, excluded from matrices).
TEST(ResponseLog, CountsGroupsAndExclusions) {
  testing::TempDir dir;
  const std::string log =
      std::string(kHeader) + Row("P1", 1, 1, "nil", "b", "", "-6", "b") +
      Row("P1", 1, 2, "nil", "b", "", "-6", "d") +
      Row("P1", 1, 3, "nil", "d", "", "-6", "d", 0, "1000") +
      Row("P1", 1, 0, "nil", "d", "", "-6", "b", 1) + Row("P1", 2, 1, "plf", "b", "b", "-6", "b") +
      Row("P1", 2, 2, "plf", "b", "g", "-6", "d") + Row("P1", 2, 3, "plf", "d", "d", "0", "d");
  const LogCube cube = Read(dir, log);
  EXPECT_EQ(cube.stats.rows, 7);
  EXPECT_EQ(cube.stats.practice_skipped, 1);
  EXPECT_EQ(cube.stats.trials, 6);
  EXPECT_EQ(cube.stats.incongruent, 1);
  EXPECT_EQ(cube.stats.participant_sessions, 2);
  EXPECT_EQ(cube.key_values[cube.KeyIndex("snr_db")], (std::vector<std::string>{"-6", "0"}));

  const auto groups = GroupMatrices(cube, {"condition", "snr_db"});
  ASSERT_EQ(groups.size(), 4u);  // nil × {-6, 0}, plf × {-6, 0}
  EXPECT_EQ(groups[0].values, (std::vector<std::string>{"nil", "-6"}));
  const ConfusionMatrix& nil = groups[0].matrix;
  EXPECT_EQ(nil.stimuli, (std::vector<std::string>{"b", "d"}));
  EXPECT_EQ(nil.counts(0, 0), 1);  // b → b
  EXPECT_EQ(nil.counts(0, 1), 1);  // b → d
  EXPECT_EQ(nil.counts(1, 1), 1);  // d → d (the practice d → b is left out)
  EXPECT_EQ(groups[0].rt_mean_ms_sum / groups[0].rt_count, (800 + 800 + 1000) / 3.0);
  EXPECT_EQ(groups[1].total(), 0);  // nil at 0 dB: an empty group, reported as "no trials"
  EXPECT_EQ(groups[2].total(), 1);  // plf at -6 dB without the McGurk trial
  EXPECT_EQ(groups[3].total(), 1);

  TrialSelection with_mcgurk;
  with_mcgurk.include_incongruent = true;
  EXPECT_EQ(
      GroupMatrices(Read(dir, log, "log.tsv", with_mcgurk), {"condition", "snr_db"})[2].total(), 2);
  with_mcgurk.stimulus = StimulusSide::kVideo;
  const auto by_video = GroupMatrices(Read(dir, log, "log.tsv", with_mcgurk), {"condition"});
  // With the video consonant as stimulus, the McGurk trial is a g stimulus answered d.
  const ConfusionMatrix& plf = by_video[1].matrix;
  EXPECT_EQ(plf.counts(plf.StimulusIndex("g"), plf.ResponseIndex("d")), 1);

  const auto mcgurk = McGurkTable(cube);
  // The incongruent row (plf, a, b-g, -6) and references for congruent b and g tokens of vowel
  // a: nil -6 b (2 trials), plf -6 b (1 trial); d tokens are not references.
  ASSERT_EQ(mcgurk.size(), 3u);
  const auto incongruent = std::find_if(mcgurk.begin(), mcgurk.end(),
                                        [](const McGurkRow& r) { return r.audio != r.video; });
  ASSERT_NE(incongruent, mcgurk.end());
  EXPECT_EQ(incongruent->condition, "plf");
  EXPECT_EQ(incongruent->n, 1);
  EXPECT_EQ(incongruent->audio_answers, 0);
  EXPECT_EQ(incongruent->response_counts[French().IndexOf("d")], 1);
}

TEST(ResponseLog, ReadsCsvWithQuotes) {
  testing::TempDir dir;
  const std::string csv =
      "participant,session,trial,condition,audio_consonant,response\n"
      "\"P, one\",1,1,nil,b,b\n"
      "\"P, one\",1,2,nil,b,m\n";
  const LogCube cube = Read(dir, csv, "log.csv");
  EXPECT_EQ(cube.trials.names(), (std::vector<std::string>{"P, one"}));
  const auto groups = GroupMatrices(cube, {"condition"});
  EXPECT_EQ(groups[0].matrix.counts(0, groups[0].matrix.ResponseIndex("m")), 1);
}

// Found by tests/fuzz/log_summary: a trial number of 10^15 asked the duplicate check for a
// bitset of petabytes. Large trial numbers are kept apart (a hash set per session): read, and
// their duplicates still found with the line of the first.
TEST(ResponseLog, HugeTrialNumbersReadAndTheirDuplicatesAreFound) {
  testing::TempDir dir;
  const LogCube cube =
      Read(dir, std::string(kHeader) + Row("P1", 1, 1000000000000000LL, "nil", "b", "", "-6", "b") +
                    Row("P1", 1, 65536, "nil", "b", "", "-6", "d") +
                    Row("P1", 1, 3, "nil", "b", "", "-6", "b"));
  EXPECT_EQ(cube.stats.trials, 3);
  EXPECT_EQ(cube.stats.participant_sessions, 1);
  const std::string log = (dir / "log.tsv").string();
  EXPECT_EQ(ErrorOf(dir, std::string(kHeader) +
                             Row("P1", 1, 1000000000000000LL, "nil", "b", "", "-6", "b") +
                             Row("P1", 1, 2, "nil", "b", "", "-6", "b") +
                             Row("P1", 1, 1000000000000000LL, "nil", "d", "", "-6", "d")),
            log +
                ":4: duplicate trial: participant 'P1', session '1', trial 1000000000000000 "
                "already appears on line 2");
}

TEST(ResponseLog, ErrorsNameFileLineAndColumn) {
  testing::TempDir dir;
  const std::string log = (dir / "log.tsv").string();
  EXPECT_EQ(ErrorOf(dir, "participant\tsession\ttrial\tcondition\tresponse\n"),
            log +
                ":1: missing required column 'audio_consonant' (the header has: participant, "
                "session, trial, condition, response)");
  EXPECT_EQ(ErrorOf(dir, std::string(kHeader) + Row("P1", 1, 1, "nil", "b", "", "-6", "x")),
            log + ":2: column 'response': unknown label 'x' (not in the inventory " +
                testing::TestData("../../corpora/data/consonants-fr.tsv").string() + ")");
  EXPECT_EQ(ErrorOf(dir, std::string(kHeader) + Row("P1", 1, 1, "nil", "b", "", "loud", "b")),
            log + ":2: column 'snr_db': expected a number of dB, got 'loud'");
  EXPECT_EQ(
      ErrorOf(dir, std::string(kHeader) + Row("P1", 1, 1, "nil", "b", "", "-6", "b", 0, "fast")),
      log + ":2: column 'rt_ms': expected a number of milliseconds, got 'fast'");
  EXPECT_EQ(ErrorOf(dir, std::string(kHeader) + "P1\t1\t1\n"),
            log + ":2: expected 16 fields like the header, got 3");
  EXPECT_EQ(
      ErrorOf(dir, std::string(kHeader) + Row("P1", 1, 1, "nil", "b", "", "-6", "b") +
                       Row("P2", 1, 1, "nil", "b", "", "-6", "b") +
                       Row("P1", 1, 1, "nil", "d", "", "-6", "d")),
      log +
          ":4: duplicate trial: participant 'P1', session '1', trial 1 already appears on line 2");
  std::string bad_practice = Row("P1", 1, 1, "nil", "b", "", "-6", "b");
  bad_practice.replace(bad_practice.rfind("\t0\t"), 3, "\tyes\t");
  EXPECT_EQ(ErrorOf(dir, std::string(kHeader) + bad_practice),
            log + ":2: column 'practice': expected 0, 1, true or false, got 'yes'");
  std::string bad_trial =
      std::string(kHeader) + "P1\t1\t1\tfirst\tnil\tx\ta\tb\t\t-6\tb\t\t800\t0\t\t\n";
  EXPECT_EQ(ErrorOf(dir, bad_trial),
            log + ":2: column 'trial': expected a non-negative integer, got 'first'");
  EXPECT_EQ(ErrorOf(dir, ""), log + ": empty file (expected a header)");
}

TEST(ResponseLog, UnknownGroupingColumnIsAnError) {
  testing::TempDir dir;
  const LogCube cube = Read(dir, std::string(kHeader) + Row("P1", 1, 1, "nil", "b", "", "-6", "b"));
  EXPECT_THROW(GroupMatrices(cube, {"block"}), core::InputError);
}

// Key columns: condition, snr_db and vowel when the log has them, then the extra keys in the
// order given, each once (a built-in one listed again is not repeated); an extra key the log
// does not have is an error naming it. The default grouping follows the log's columns.
TEST(ResponseLog, KeyColumnsAreTheBuiltInOnesThenTheExtraKeys) {
  testing::TempDir dir;
  const auto path = dir / "log.tsv";
  testing::WriteText(path, std::string(kHeader) + Row("P1", 1, 1, "nil", "b", "", "-6", "b"));
  LogOptions options;
  options.quiet = true;
  options.extra_keys = {"block", "condition", "vowel", "participant", "block"};
  const LogCube cube = ReadResponseLog(path.string(), French(), options);
  EXPECT_EQ(cube.key_columns,
            (std::vector<std::string>{"condition", "snr_db", "vowel", "block", "participant"}));
  EXPECT_EQ(DefaultGrouping(cube), (std::vector<std::string>{"condition", "snr_db"}));

  const auto bare = dir / "bare.tsv";
  testing::WriteText(bare,
                     "participant\tsession\ttrial\tcondition\taudio_consonant\tresponse\n"
                     "P1\t1\t1\tnil\tb\tb\n");
  const LogCube bare_cube = ReadResponseLog(bare.string(), French(), LogOptions{{}, {}, true});
  EXPECT_EQ(bare_cube.key_columns, std::vector<std::string>{"condition"});
  EXPECT_EQ(DefaultGrouping(bare_cube), std::vector<std::string>{"condition"});

  options.extra_keys = {"snr_db"};
  try {
    ReadResponseLog(bare.string(), French(), options);
    ADD_FAILURE() << "no error for a grouping column the log does not have";
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              bare.string() +
                  ":1: no column 'snr_db' to group by (the log's columns: participant, session, "
                  "trial, condition, audio_consonant, response)");
  }
}

}  // namespace
}  // namespace plavis::analysis
