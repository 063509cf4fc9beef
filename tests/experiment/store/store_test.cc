#include "experiment/store/store.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <regex>
#include <thread>
#include <vector>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/text.h"
#include "experiment/store/sqlite.h"
#include "tests/test_util.h"

namespace plavis::experiment {
namespace {

using core::Json;
using testing::TempDir;
using testing::WriteText;

/// One stimulus per condition ([aba] at −6 dB) and two sessions, nil with one practice trial
/// and natural without: the plan is the same for everyone and known by hand —
/// position 0 = (nil, 0, practice), 1 = (nil, 1), 2 = (natural, 0).
struct Fixture {
  TempDir dir;
  ExperimentDesign design;
  StimulusSet set;
  Fixture() {
    Json files = Json::array();
    for (const char* cond : {"nil", "natural"})
      files.push_back({{"file", std::string(cond) + "/" + cond + "_aba_snr-6.mp4"},
                       {"id", std::string(cond) + "_aba_snr-6"},
                       {"condition", cond},
                       {"container", "mp4"},
                       {"vowel", "a"},
                       {"audio_consonant", "b"},
                       {"video_consonant", cond == std::string("nil") ? "b" : "g"},
                       {"snr_db", -6.5}});
    std::filesystem::create_directories(dir / "set");
    WriteText(dir / "set" / "manifest.json", Json{{"files", files}}.dump());
    set = ReadStimulusSet(dir / "set", "mp4");
    Json d = ExperimentOneJson();
    d["no_repeat_consecutive"] = false;
    d["sessions"] = Json::array({{{"name", "nil"}, {"condition", "nil"}, {"practice", 1}},
                                 {{"name", "natural"}, {"condition", "natural"}}});
    design = ParseExperimentDesign(d, "test");
  }
  std::filesystem::path db() const { return dir / "store.sqlite"; }
};

ResponseInput Answer(const std::string& session, int trial, const std::string& response) {
  ResponseInput r;
  r.session = session;
  r.trial = trial;
  r.response = response;
  r.rt_ms = 812.4;
  r.rt_first_frame_ms = 1630.2;
  r.presented_at = "2026-12-13T16:40:00.123Z";
  r.answered_at = "2026-12-13T16:40:01.753Z";
  return r;
}

TEST(ExperimentStore, CreatesParticipantsWithTheirPlan) {
  Fixture f;
  Store store(f.db());
  const Participant p = store.CreateParticipant(f.design, f.set, "fr", false, "aa");
  EXPECT_EQ(p.id, "p0001");
  EXPECT_EQ(p.index, 1);
  EXPECT_TRUE(
      std::regex_match(p.created_at, std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)")));
  const Participant s = store.CreateParticipant(f.design, f.set, "en", true, "bb");
  EXPECT_EQ(s.id, "sim-0002");
  const std::vector<StoredTrial> plan = store.Plan("p0001");
  ASSERT_EQ(plan.size(), 3u);
  EXPECT_EQ(plan[0].session, "nil");
  EXPECT_EQ(plan[0].trial, 0);
  EXPECT_TRUE(plan[0].practice);
  EXPECT_EQ(plan[1].session, "nil");
  EXPECT_EQ(plan[1].trial, 1);
  EXPECT_FALSE(plan[1].practice);
  EXPECT_EQ(plan[2].session, "natural");
  EXPECT_EQ(plan[2].block, 1);
  EXPECT_EQ(plan[2].stimulus.file, "natural/natural_aba_snr-6.mp4");
  EXPECT_EQ(plan[2].stimulus.video_consonant, "g");
  EXPECT_EQ(store.FindByToken("bb")->id, "sim-0002");
  EXPECT_FALSE(store.FindByToken("cc"));
  EXPECT_THROW(store.CreateParticipant(f.design, f.set, "fr", false, "aa"), core::Error);
  EXPECT_EQ(store.Participants().size(), 2u);  // the failed insert left nothing
  EXPECT_EQ(store.Plan("p0003").size(), 0u);
}

TEST(ExperimentStore, ResponseSubmittedTwiceIsStoredOnce) {
  Fixture f;
  Store store(f.db());
  store.CreateParticipant(f.design, f.set, "fr", false, "aa");
  EXPECT_EQ(store.Submit("p0001", Answer("nil", 0, "b"), "r1"), SubmitStatus::kStored);
  EXPECT_EQ(store.Submit("p0001", Answer("nil", 0, "b"), "r2"), SubmitStatus::kDuplicate);
  EXPECT_EQ(store.ResponseCount(), 1);
  EXPECT_EQ(store.Submit("p0001", Answer("nil", 0, "d"), "r3"), SubmitStatus::kConflict);
  EXPECT_EQ(store.ResponseCount(), 1);
  const std::string log = store.ExportTsv();
  EXPECT_NE(log.find("\tb\t1\t812.4\t1\t"), std::string::npos) << log;  // the first answer kept
  EXPECT_EQ(log.find("\td\t"), std::string::npos) << log;
}

TEST(ExperimentStore, ConcurrentAnswersShareACommitAndNoneReturnsBeforeIt) {
  Fixture f;
  Store store(f.db());
  for (int k = 0; k < 8; ++k)
    store.CreateParticipant(f.design, f.set, "fr", false, "token" + std::to_string(k));
  // Another connection holds the write lock: the first answer's commit waits for it (SQLite's
  // busy timeout, 5 s) while the seven others arrive and queue behind it.
  SqliteDb other(f.db());
  other.Exec("BEGIN IMMEDIATE");
  std::vector<SubmitStatus> statuses(8, SubmitStatus::kDuplicate);
  std::atomic<int> returned = 0;
  std::vector<std::thread> answering;
  for (int k = 0; k < 8; ++k)
    answering.emplace_back([&, k] {
      // Six answer their first trial; p0007 a trial that is not in its plan, p0008 a trial
      // that is not its current one: each answer has its own status in the shared commit.
      const ResponseInput in = k == 6   ? Answer("nil", 7, "b")
                               : k == 7 ? Answer("natural", 0, "b")
                                        : Answer("nil", 0, "b");
      statuses[k] = store.Submit(core::Format("p%04d", k + 1), in, "r");
      ++returned;
    });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(returned, 0) << "an answer was acknowledged before its commit";
  EXPECT_EQ(store.ResponseCount(), 0);
  other.Exec("COMMIT");
  for (std::thread& t : answering) t.join();
  for (int k = 0; k < 6; ++k) EXPECT_EQ(statuses[k], SubmitStatus::kStored) << k;
  EXPECT_EQ(statuses[6], SubmitStatus::kUnknownTrial);
  EXPECT_EQ(statuses[7], SubmitStatus::kOutOfOrder);
  EXPECT_EQ(store.ResponseCount(), 6);
  // The eight creations, one after the other, made eight commits. Then the first answer's
  // commit holds the answers that had arrived when it began (at least one), the next all the
  // others: two commits at most, where one per answer would make eight.
  const CommitCounts counts = store.commit_counts();
  EXPECT_EQ(counts.writes, 8 + 8);
  EXPECT_GE(counts.commits, 8 + 1);
  EXPECT_LE(counts.commits, 8 + 2);
  // And they are on disk: a new connection (a restart) reads them.
  Store reopened(f.db());
  EXPECT_EQ(reopened.ResponseCount(), 6);
}

TEST(ExperimentStore, RefusesUnknownAndOutOfOrderTrials) {
  Fixture f;
  Store store(f.db());
  store.CreateParticipant(f.design, f.set, "fr", false, "aa");
  store.CreateParticipant(f.design, f.set, "fr", false, "bb");
  EXPECT_EQ(store.Submit("p0001", Answer("nil", 1, "b"), "r"), SubmitStatus::kOutOfOrder);
  EXPECT_EQ(store.Submit("p0001", Answer("natural", 0, "b"), "r"), SubmitStatus::kOutOfOrder);
  EXPECT_EQ(store.Submit("p0001", Answer("nil", 2, "b"), "r"), SubmitStatus::kUnknownTrial);
  EXPECT_EQ(store.Submit("p0001", Answer("plf", 0, "b"), "r"), SubmitStatus::kUnknownTrial);
  EXPECT_EQ(store.Submit("p0009", Answer("nil", 0, "b"), "r"), SubmitStatus::kUnknownTrial);
  EXPECT_EQ(store.ResponseCount(), 0);
  // Another participant's answers do not move this one's resume point.
  EXPECT_EQ(store.Submit("p0002", Answer("nil", 0, "b"), "r"), SubmitStatus::kStored);
  EXPECT_EQ(store.NextTrial("p0001")->position, 0);
  EXPECT_EQ(store.NextTrial("p0002")->position, 1);
}

TEST(ExperimentStore, ResumesAtTheFirstUnansweredTrial) {
  Fixture f;
  Store store(f.db());
  store.CreateParticipant(f.design, f.set, "fr", false, "aa");
  EXPECT_EQ(store.Progress("p0001").done, 0);
  EXPECT_EQ(store.Progress("p0001").total, 3);
  ASSERT_EQ(store.Submit("p0001", Answer("nil", 0, "b"), "r"), SubmitStatus::kStored);
  ASSERT_EQ(store.Submit("p0001", Answer("nil", 1, "m"), "r"), SubmitStatus::kStored);
  const auto next = store.NextTrial("p0001");
  ASSERT_TRUE(next);
  EXPECT_EQ(next->session, "natural");
  EXPECT_EQ(next->trial, 0);
  ASSERT_EQ(store.Submit("p0001", Answer("natural", 0, "g"), "r"), SubmitStatus::kStored);
  EXPECT_FALSE(store.NextTrial("p0001"));
  EXPECT_EQ(store.Progress("p0001").done, 3);
}

TEST(ExperimentStore, ExportColumnsAndValuesByHand) {
  Fixture f;
  Store store(f.db());
  store.CreateParticipant(f.design, f.set, "fr", false, "aa");
  ResponseInput a = Answer("nil", 0, "b");
  ASSERT_EQ(store.Submit("p0001", a, "r"), SubmitStatus::kStored);
  ResponseInput b = Answer("nil", 1, "d");
  b.rt_ms = 500;
  b.rt_first_frame_ms.reset();
  ASSERT_EQ(store.Submit("p0001", b, "r"), SubmitStatus::kStored);
  ASSERT_EQ(store.Submit("p0001", Answer("natural", 0, "g"), "r"), SubmitStatus::kStored);
  const std::string t1 = "2026-12-13T16:40:00.123Z", t2 = "2026-12-13T16:40:01.753Z";
  const std::string expected =
      "participant\tsession\tblock\ttrial\tcondition\tstimulus\tvowel\taudio_consonant\t"
      "video_consonant\tsnr_db\tresponse\tcorrect\trt_ms\tpractice\tpresented_at\tanswered_at\t"
      "rt_first_frame_ms\n"
      "p0001\tnil\t0\t0\tnil\tnil/nil_aba_snr-6.mp4\ta\tb\tb\t-6.5\tb\t1\t812.4\t1\t" +
      t1 + "\t" + t2 + "\t1630.2\n" +
      "p0001\tnil\t0\t1\tnil\tnil/nil_aba_snr-6.mp4\ta\tb\tb\t-6.5\td\t0\t500\t0\t" + t1 + "\t" +
      t2 + "\t\n" +
      "p0001\tnatural\t1\t0\tnatural\tnatural/natural_aba_snr-6.mp4\ta\tb\tg\t-6.5\tg\t0\t812.4\t"
      "0\t" +
      t1 + "\t" + t2 + "\t1630.2\n";
  EXPECT_EQ(store.ExportTsv(), expected);
  ExportResponseLog(store, f.dir / "out" / "log.tsv");
  EXPECT_EQ(core::ReadFile(f.dir / "out" / "log.tsv"), expected);
}

TEST(ExperimentStore, ReopeningKeepsEverything) {
  Fixture f;
  std::string before;
  {
    Store store(f.db());
    store.CreateParticipant(f.design, f.set, "fr", false, "aa");
    ASSERT_EQ(store.Submit("p0001", Answer("nil", 0, "b"), "r"), SubmitStatus::kStored);
    store.AddEvent("p0001", "stall", "waiting 2 s", "2026-12-13T16:40:00.000Z", "r");
    before = store.ExportTsv();
    // WAL mode: the commit went to the write-ahead log next to the database.
    EXPECT_TRUE(std::filesystem::exists(f.dir / "store.sqlite-wal"));
  }
  Store store(f.db());
  EXPECT_EQ(store.ExportTsv(), before);
  EXPECT_EQ(store.EventCount(), 1);
  EXPECT_EQ(store.FindByToken("aa")->id, "p0001");
  EXPECT_EQ(store.NextTrial("p0001")->position, 1);
  EXPECT_EQ(store.Submit("p0001", Answer("nil", 0, "b"), "r"), SubmitStatus::kDuplicate);
  EXPECT_EQ(store.CreateParticipant(f.design, f.set, "fr", false, "bb").id, "p0002");
}

TEST(ExperimentStore, IdempotencyKeyReturnsTheSameParticipant) {
  Fixture f;
  Store store(f.db());
  bool created = false;
  const Participant a =
      store.CreateParticipant(f.design, f.set, "fr", false, "aa", "key-0123456789abcdef", &created);
  EXPECT_TRUE(created);
  const Participant again =
      store.CreateParticipant(f.design, f.set, "fr", false, "bb", "key-0123456789abcdef", &created);
  EXPECT_FALSE(created);
  EXPECT_EQ(again.id, "p0001");
  EXPECT_EQ(again.token, "aa");  // the first creation's token, not the retry's
  EXPECT_EQ(store.Participants().size(), 1u);
  EXPECT_EQ(store.Plan("p0001").size(), 3u);  // the plan was not stored twice
  // Participants without a key never collide (NULLs are distinct in the UNIQUE index).
  store.CreateParticipant(f.design, f.set, "fr", false, "cc");
  store.CreateParticipant(f.design, f.set, "fr", false, "dd", "", &created);
  EXPECT_TRUE(created);
  EXPECT_EQ(store.Participants().size(), 3u);
}

TEST(ExperimentStore, VersionOneStoreIsMigratedAndKeepsItsData) {
  // A store as plavis wrote it before the idempotency keys (schema version 1: participants without
  // idempotency_key), written here with SQLite directly, with one participant and one answer.
  Fixture f;
  {
    SqliteDb db(f.db());
    db.Exec(R"sql(
      CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
      INSERT INTO meta VALUES ('schema_version', '1');
      CREATE TABLE participants (id TEXT PRIMARY KEY, token TEXT UNIQUE NOT NULL,
        idx INTEGER UNIQUE NOT NULL, language TEXT NOT NULL, created_at TEXT NOT NULL,
        simulated INTEGER NOT NULL);
      INSERT INTO participants VALUES ('p0001', 'aa', 1, 'fr', '2026-12-01T10:00:00.000Z', 0);
      CREATE TABLE trials (participant TEXT NOT NULL REFERENCES participants(id),
        position INTEGER NOT NULL, session TEXT NOT NULL, session_index INTEGER NOT NULL,
        block INTEGER NOT NULL, trial INTEGER NOT NULL, practice INTEGER NOT NULL,
        condition TEXT NOT NULL, stimulus TEXT NOT NULL, stimulus_id TEXT NOT NULL,
        vowel TEXT NOT NULL, audio_consonant TEXT NOT NULL, video_consonant TEXT NOT NULL,
        snr_db REAL NOT NULL, PRIMARY KEY (participant, session, trial),
        UNIQUE (participant, position));
      INSERT INTO trials VALUES ('p0001', 0, 'nil', 0, 0, 0, 1, 'nil', 'nil/nil_aba_snr-6.mp4',
        'nil_aba_snr-6', 'a', 'b', 'b', -6.5);
      INSERT INTO trials VALUES ('p0001', 1, 'nil', 0, 0, 1, 0, 'nil', 'nil/nil_aba_snr-6.mp4',
        'nil_aba_snr-6', 'a', 'b', 'b', -6.5);
      CREATE TABLE responses (participant TEXT NOT NULL, session TEXT NOT NULL,
        trial INTEGER NOT NULL, response TEXT NOT NULL, correct INTEGER NOT NULL, rt_ms REAL,
        rt_first_frame_ms REAL, presented_at TEXT NOT NULL, answered_at TEXT NOT NULL,
        received_at TEXT NOT NULL, PRIMARY KEY (participant, session, trial));
      INSERT INTO responses VALUES ('p0001', 'nil', 0, 'b', 1, 812.4, NULL,
        '2026-12-01T10:00:01.000Z', '2026-12-01T10:00:02.000Z', '2026-12-01T10:00:02.001Z');
      CREATE TABLE events (id INTEGER PRIMARY KEY AUTOINCREMENT, participant TEXT NOT NULL,
        kind TEXT NOT NULL, detail TEXT NOT NULL, at TEXT NOT NULL, received_at TEXT NOT NULL);
    )sql");
  }
  {
    Store store(f.db());
    EXPECT_EQ(store.FindByToken("aa")->id, "p0001");
    EXPECT_EQ(store.ResponseCount(), 1);
    EXPECT_EQ(store.NextTrial("p0001")->position, 1);
    const std::string tsv = store.ExportTsv();
    EXPECT_NE(
        tsv.find("p0001\tnil\t0\t0\tnil\tnil/nil_aba_snr-6.mp4\ta\tb\tb\t-6.5\tb\t1\t812.4\t1\t"
                 "2026-12-01T10:00:01.000Z\t2026-12-01T10:00:02.000Z\t\n"),
        std::string::npos)
        << tsv;
    bool created = false;
    EXPECT_EQ(
        store.CreateParticipant(f.design, f.set, "fr", false, "bb", "k-0123456789abcdef", &created)
            .id,
        "p0002");
    EXPECT_TRUE(created);
  }
  SqliteDb db(f.db());
  SqliteStmt version(db, "SELECT value FROM meta WHERE key = 'schema_version'");
  ASSERT_TRUE(version.Step());
  EXPECT_EQ(version.Text(0), "2");
  Store reopened(f.db());  // a migrated store opens as a version-2 one
  EXPECT_EQ(reopened.Participants().size(), 2u);
}

TEST(ExperimentStore, NewerSchemaIsRefused) {
  Fixture f;
  { Store store(f.db()); }
  { SqliteDb(f.db()).Exec("UPDATE meta SET value = '3' WHERE key = 'schema_version'"); }
  try {
    Store store(f.db());
    ADD_FAILURE() << "opened a version-3 store";
  } catch (const core::InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("store schema version 3, this plavis reads versions 1 to 2"),
        std::string::npos)
        << e.what();
  }
}

TEST(ExperimentStore, NotADatabaseIsAnInputError) {
  TempDir dir;
  WriteText(dir / "store.sqlite", "this is not SQLite, but long enough to be read as a header...");
  EXPECT_THROW(Store(dir / "store.sqlite"), core::InputError);
}

}  // namespace
}  // namespace plavis::experiment
