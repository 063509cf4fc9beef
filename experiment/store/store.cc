#include "experiment/store/store.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <functional>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/text.h"

namespace plavis::experiment {
namespace {

// Version 2 adds participants.idempotency_key; a version-1 store is migrated in
// place when it is opened (Migrate), its data untouched.
constexpr int kSchemaVersion = 2;

// docs/EXPERIMENT.md "The store". The plan is stored row by row so that a resume never re-draws
// and the export does not need the design; responses are keyed as the contract's idempotence.
constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS participants (
  id TEXT PRIMARY KEY,
  token TEXT UNIQUE NOT NULL,
  idx INTEGER UNIQUE NOT NULL,
  language TEXT NOT NULL,
  created_at TEXT NOT NULL,
  simulated INTEGER NOT NULL,
  idempotency_key TEXT);
CREATE TABLE IF NOT EXISTS trials (
  participant TEXT NOT NULL REFERENCES participants(id),
  position INTEGER NOT NULL,
  session TEXT NOT NULL,
  session_index INTEGER NOT NULL,
  block INTEGER NOT NULL,
  trial INTEGER NOT NULL,
  practice INTEGER NOT NULL,
  condition TEXT NOT NULL,
  stimulus TEXT NOT NULL,
  stimulus_id TEXT NOT NULL,
  vowel TEXT NOT NULL,
  audio_consonant TEXT NOT NULL,
  video_consonant TEXT NOT NULL,
  snr_db REAL NOT NULL,
  PRIMARY KEY (participant, session, trial),
  UNIQUE (participant, position));
CREATE TABLE IF NOT EXISTS responses (
  participant TEXT NOT NULL,
  session TEXT NOT NULL,
  trial INTEGER NOT NULL,
  response TEXT NOT NULL,
  correct INTEGER NOT NULL,
  rt_ms REAL,
  rt_first_frame_ms REAL,
  presented_at TEXT NOT NULL,
  answered_at TEXT NOT NULL,
  received_at TEXT NOT NULL,
  PRIMARY KEY (participant, session, trial),
  FOREIGN KEY (participant, session, trial) REFERENCES trials(participant, session, trial));
CREATE TABLE IF NOT EXISTS events (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  participant TEXT NOT NULL,
  kind TEXT NOT NULL,
  detail TEXT NOT NULL,
  at TEXT NOT NULL,
  received_at TEXT NOT NULL);
)sql";

constexpr const char* kTrialColumns =
    "position, session, session_index, block, trial, practice, condition, stimulus, stimulus_id, "
    "vowel, audio_consonant, video_consonant, snr_db";

StoredTrial ReadTrial(const SqliteStmt& s) {
  StoredTrial t;
  t.position = static_cast<int>(s.Int(0));
  t.session = s.Text(1);
  t.session_index = static_cast<int>(s.Int(2));
  t.block = static_cast<int>(s.Int(3));
  t.trial = static_cast<int>(s.Int(4));
  t.practice = s.Int(5) != 0;
  t.stimulus.condition = s.Text(6);
  t.stimulus.file = s.Text(7);
  t.stimulus.id = s.Text(8);
  t.stimulus.vowel = s.Text(9);
  t.stimulus.audio_consonant = s.Text(10);
  t.stimulus.video_consonant = s.Text(11);
  t.stimulus.snr_db = s.Double(12);
  return t;
}

Participant ReadParticipant(const SqliteStmt& s) {
  return Participant{s.Text(0), s.Text(1), static_cast<int>(s.Int(2)),
                     s.Text(3), s.Text(4), s.Int(5) != 0};
}

constexpr const char* kParticipantColumns = "id, token, idx, language, created_at, simulated";

/// Whether `table` has `column` (PRAGMA table_info).
bool HasColumn(SqliteDb& db, const std::string& table, const std::string& column) {
  SqliteStmt s(db, "PRAGMA table_info(" + table + ")");
  while (s.Step())
    if (s.Text(1) == column) return true;
  return false;
}

/// Brings a store of an older schema version to kSchemaVersion, inside the caller's
/// transaction, and (re)creates the indexes every version has.
void Migrate(SqliteDb& db, int from) {
  if (from < 2 && !HasColumn(db, "participants", "idempotency_key"))
    db.Exec("ALTER TABLE participants ADD COLUMN idempotency_key TEXT");
  // NULL keys (participants created without one) are distinct in a UNIQUE index.
  db.Exec(
      "CREATE UNIQUE INDEX IF NOT EXISTS participants_idempotency_key ON "
      "participants(idempotency_key)");
}

/// Refuses, before SQLite touches it, a store file that exists but cannot be a database: an
/// empty file would otherwise be taken for a new store and silently started afresh.
void CheckExistingFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size == 0)
    throw core::InputError(path.string() +
                           ": the store is an empty file (truncated?); it was left as it is. "
                           "Restore it from a backup, or remove it to start a new experiment");
}

/// PRAGMA quick_check: a truncated or overwritten store is reported at start-up, not at the
/// first answer it cannot store.
void CheckIntegrity(SqliteDb& db, const std::filesystem::path& path) {
  std::string problems;
  try {
    SqliteStmt s(db, "PRAGMA quick_check");
    while (s.Step() && problems.size() < 400)
      if (s.Text(0) != "ok") problems += (problems.empty() ? "" : "; ") + s.Text(0);
  } catch (const core::Error&) {
    // quick_check itself stops at a page it cannot read (SQLITE_CORRUPT); other failures
    // (not a database at all) are reported as such by the caller.
    if ((sqlite3_errcode(db.get()) & 0xff) != SQLITE_CORRUPT) throw;
    problems = sqlite3_errmsg(db.get());
  }
  if (!problems.empty())
    throw core::InputError(path.string() + ": the store is damaged (SQLite quick_check: " +
                           problems + "); it was left as it is: restore it from a backup");
}

std::string OptionalNumber(const SqliteStmt& s, int column) {
  return s.IsNull(column) ? std::string() : core::FormatNumber(s.Double(column));
}

}  // namespace

std::string NowIso8601() { return core::Iso8601Utc(std::chrono::system_clock::now()); }

const std::vector<std::string>& ResponseLogColumns() {
  static const std::vector<std::string> columns = {
      "participant", "session",          "block",
      "trial",       "condition",        "stimulus",
      "vowel",       "audio_consonant",  "video_consonant",
      "snr_db",      "response",         "correct",
      "rt_ms",       "practice",         "presented_at",
      "answered_at", "rt_first_frame_ms"};
  return columns;
}

Store::Store(const std::filesystem::path& path) : db_((CheckExistingFile(path), path)) {
  try {
    CheckIntegrity(db_, path);
    // WAL: readers (an export) never block the writer; synchronous = FULL: every commit is
    // fsynced to the WAL before sqlite3_step returns
    // (https://sqlite.org/pragma.html#pragma_synchronous).
    db_.Exec("PRAGMA journal_mode = WAL");
    db_.Exec("PRAGMA synchronous = FULL");
    db_.Exec("PRAGMA foreign_keys = ON");
    SqliteTransaction tx(db_);
    db_.Exec(kSchema);
    SqliteStmt version(db_, "SELECT value FROM meta WHERE key = 'schema_version'");
    int from = kSchemaVersion;
    if (version.Step()) {
      const std::string v = version.Text(0);
      if (v != "1" && v != std::to_string(kSchemaVersion))
        throw core::InputError(path.string() + ": store schema version " + v +
                               ", this plavis reads versions 1 to " +
                               std::to_string(kSchemaVersion));
      from = std::stoi(v);
    }
    Migrate(db_, from);
    SqliteStmt(db_, "INSERT OR REPLACE INTO meta (key, value) VALUES ('schema_version', ?1)")
        .Bind(1, std::to_string(kSchemaVersion))
        .Run();
    tx.Commit();
  } catch (const core::InputError&) {
    throw;
  } catch (const core::Error& e) {
    throw core::InputError(path.string() + ": not a usable plavis experiment store (" + e.what() +
                           ")");
  }
  SqliteStmt mode(db_, "PRAGMA journal_mode");
  if (!mode.Step() || mode.Text(0) != "wal")
    throw core::Error(path.string() + ": SQLite refused WAL mode (journal_mode = " + mode.Text(0) +
                      ")");
  reader_.emplace(path);
  reader_->Exec("PRAGMA query_only = ON");
}

Participant Store::CreateParticipant(const ExperimentDesign& design, const StimulusSet& set,
                                     const std::string& language, bool simulated,
                                     const std::string& token, const std::string& idempotency_key,
                                     bool* created) {
  if (created != nullptr) *created = false;
  Participant p;
  bool inserted = false;
  Write([&] {
    inserted = InsertParticipant(design, set, language, simulated, token, idempotency_key, p);
  });
  if (created != nullptr) *created = inserted;  // committed: Write returned
  return p;
}

bool Store::InsertParticipant(const ExperimentDesign& design, const StimulusSet& set,
                              const std::string& language, bool simulated, const std::string& token,
                              const std::string& idempotency_key, Participant& p) {
  if (!idempotency_key.empty()) {
    SqliteStmt same(db_, std::string("SELECT ") + kParticipantColumns +
                             " FROM participants WHERE idempotency_key = ?1");
    same.Bind(1, idempotency_key);
    if (same.Step()) {  // a retried creation
      p = ReadParticipant(same);
      return false;
    }
  }
  SqliteStmt max(db_, "SELECT COALESCE(MAX(idx), 0) FROM participants");
  max.Step();
  p.index = static_cast<int>(max.Int(0)) + 1;
  p.id = core::Format(simulated ? "sim-%04d" : "p%04d", p.index);
  p.token = token;
  p.language = language;
  p.created_at = NowIso8601();
  p.simulated = simulated;
  SqliteStmt(db_,
             "INSERT INTO participants (id, token, idx, language, created_at, simulated, "
             "idempotency_key) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)")
      .Bind(1, p.id)
      .Bind(2, p.token)
      .Bind(3, std::int64_t{p.index})
      .Bind(4, p.language)
      .Bind(5, p.created_at)
      .Bind(6, std::int64_t{simulated ? 1 : 0})
      .BindText(7, idempotency_key.empty() ? std::optional<std::string>() : idempotency_key)
      .Run();
  SqliteStmt insert(db_, std::string("INSERT INTO trials (participant, ") + kTrialColumns +
                             ") VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, "
                             "?14)");
  for (const PlannedTrial& t : PlanParticipant(design, set, p.index)) {
    insert.Bind(1, p.id)
        .Bind(2, std::int64_t{t.position})
        .Bind(3, design.sessions[t.session_index].name)
        .Bind(4, std::int64_t{t.session_index})
        .Bind(5, std::int64_t{t.block})
        .Bind(6, std::int64_t{t.trial})
        .Bind(7, std::int64_t{t.practice ? 1 : 0})
        .Bind(8, t.stimulus.condition)
        .Bind(9, t.stimulus.file)
        .Bind(10, t.stimulus.id)
        .Bind(11, t.stimulus.vowel)
        .Bind(12, t.stimulus.audio_consonant)
        .Bind(13, t.stimulus.video_consonant)
        .Bind(14, t.stimulus.snr_db)
        .Run();
  }
  return true;
}

std::optional<Participant> Store::FindByToken(const std::string& token) {
  std::lock_guard lock(read_mutex_);
  SqliteStmt s(*reader_, std::string("SELECT ") + kParticipantColumns +
                             " FROM participants WHERE token = ?1");
  s.Bind(1, token);
  if (!s.Step()) return std::nullopt;
  return ReadParticipant(s);
}

std::vector<Participant> Store::Participants() {
  std::lock_guard lock(read_mutex_);
  SqliteStmt s(*reader_,
               std::string("SELECT ") + kParticipantColumns + " FROM participants ORDER BY idx");
  std::vector<Participant> out;
  while (s.Step()) out.push_back(ReadParticipant(s));
  return out;
}

std::vector<StoredTrial> Store::Plan(const std::string& participant) {
  std::lock_guard lock(read_mutex_);
  SqliteStmt s(*reader_, std::string("SELECT ") + kTrialColumns +
                             " FROM trials WHERE participant = ?1 ORDER BY position");
  s.Bind(1, participant);
  std::vector<StoredTrial> out;
  while (s.Step()) out.push_back(ReadTrial(s));
  return out;
}

std::optional<StoredTrial> Store::NextTrial(const std::string& participant) {
  std::lock_guard lock(read_mutex_);
  SqliteStmt s(*reader_, std::string("SELECT ") + kTrialColumns +
                             " FROM trials t WHERE participant = ?1 AND NOT EXISTS (SELECT 1 FROM "
                             "responses r WHERE r.participant = t.participant AND r.session = "
                             "t.session AND r.trial = t.trial) ORDER BY position LIMIT 1");
  s.Bind(1, participant);
  if (!s.Step()) return std::nullopt;
  return ReadTrial(s);
}

ProgressCount Store::Progress(const std::string& participant) {
  std::lock_guard lock(read_mutex_);
  SqliteStmt s(*reader_,
               "SELECT (SELECT COUNT(*) FROM responses WHERE participant = ?1), "
               "(SELECT COUNT(*) FROM trials WHERE participant = ?1)");
  s.Bind(1, participant);
  s.Step();
  return ProgressCount{static_cast<int>(s.Int(0)), static_cast<int>(s.Int(1))};
}

/// A write waiting for the transaction that commits it (on its caller's stack).
struct Store::PendingWrite {
  std::function<void()> write;
  std::exception_ptr error;
  bool done;  // its transaction has ended (committed, or failed: error)
};

void Store::Write(std::function<void()> write) {
  PendingWrite me{std::move(write), nullptr, false};
  std::unique_lock lock(queue_mutex_);
  queue_.push_back(&me);
  while (!me.done) {
    if (committing_) {  // another caller commits: this write waits for the next transaction
      committed_.wait(lock);
      continue;
    }
    // Commit every write waiting now, this one included, in one transaction.
    std::vector<PendingWrite*> batch;
    batch.swap(queue_);
    committing_ = true;
    lock.unlock();
    CommitBatch(batch);
    lock.lock();
    committing_ = false;
    for (PendingWrite* p : batch) p->done = true;
    committed_.notify_all();
  }
  if (me.error) std::rethrow_exception(me.error);
}

CommitCounts Store::commit_counts() {
  std::lock_guard lock(mutex_);
  return counts_;
}

void Store::CommitBatch(const std::vector<PendingWrite*>& batch) {
  std::lock_guard lock(mutex_);
  try {
    SqliteTransaction tx(db_);
    for (PendingWrite* p : batch) {
      db_.Exec("SAVEPOINT write");
      try {
        p->write();
        db_.Exec("RELEASE write");
      } catch (const StoreUnavailable&) {
        throw;  // the disk: the whole transaction fails
      } catch (...) {
        p->error = std::current_exception();
        db_.Exec("ROLLBACK TO write");
        db_.Exec("RELEASE write");
      }
    }
    tx.Commit();  // synchronous = FULL: every write of the batch is on disk when this returns
    ++counts_.commits;
    counts_.writes += static_cast<std::int64_t>(batch.size());
  } catch (...) {
    // Rolled back (the transaction's destructor): nothing of the batch is stored.
    for (PendingWrite* p : batch) p->error = std::current_exception();
  }
}

SubmitStatus Store::Submit(const std::string& participant, const ResponseInput& input,
                           const std::string& received_at) {
  SubmitStatus status = SubmitStatus::kStored;
  Write([&] { status = SubmitInTransaction(participant, input, received_at); });
  return status;  // acknowledged only now: its transaction is on disk
}

SubmitStatus Store::SubmitInTransaction(const std::string& participant, const ResponseInput& input,
                                        const std::string& received_at) {
  SqliteStmt trial(db_,
                   "SELECT position, audio_consonant FROM trials WHERE participant = ?1 AND "
                   "session = ?2 AND trial = ?3");
  trial.Bind(1, participant).Bind(2, input.session).Bind(3, std::int64_t{input.trial});
  if (!trial.Step()) return SubmitStatus::kUnknownTrial;
  const int position = static_cast<int>(trial.Int(0));
  const std::string audio_consonant = trial.Text(1);

  SqliteStmt existing(db_,
                      "SELECT response FROM responses WHERE participant = ?1 AND session = ?2 "
                      "AND trial = ?3");
  existing.Bind(1, participant).Bind(2, input.session).Bind(3, std::int64_t{input.trial});
  if (existing.Step())
    return existing.Text(0) == input.response ? SubmitStatus::kDuplicate : SubmitStatus::kConflict;

  // Only the first unanswered trial may be answered: answers arrive in the plan's order.
  SqliteStmt first(db_,
                   "SELECT MIN(position) FROM trials t WHERE participant = ?1 AND NOT EXISTS "
                   "(SELECT 1 FROM responses r WHERE r.participant = t.participant AND "
                   "r.session = t.session AND r.trial = t.trial)");
  first.Bind(1, participant);
  if (!first.Step() || first.IsNull(0) || first.Int(0) != position)
    return SubmitStatus::kOutOfOrder;

  SqliteStmt(db_,
             "INSERT INTO responses (participant, session, trial, response, correct, rt_ms, "
             "rt_first_frame_ms, presented_at, answered_at, received_at) VALUES (?1, ?2, ?3, ?4, "
             "?5, ?6, ?7, ?8, ?9, ?10)")
      .Bind(1, participant)
      .Bind(2, input.session)
      .Bind(3, std::int64_t{input.trial})
      .Bind(4, input.response)
      .Bind(5, std::int64_t{input.response == audio_consonant ? 1 : 0})
      .Bind(6, input.rt_ms)
      .Bind(7, input.rt_first_frame_ms)
      .Bind(8, input.presented_at)
      .Bind(9, input.answered_at)
      .Bind(10, received_at)
      .Run();
  return SubmitStatus::kStored;
}

void Store::AddEvent(const std::string& participant, const std::string& kind,
                     const std::string& detail, const std::string& at,
                     const std::string& received_at) {
  Write([&] {
    SqliteStmt(db_,
               "INSERT INTO events (participant, kind, detail, at, received_at) VALUES (?1, ?2, "
               "?3, ?4, ?5)")
        .Bind(1, participant)
        .Bind(2, kind)
        .Bind(3, detail)
        .Bind(4, at)
        .Bind(5, received_at)
        .Run();
  });
}

int Store::ResponseCount() {
  std::lock_guard lock(read_mutex_);
  SqliteStmt s(*reader_, "SELECT COUNT(*) FROM responses");
  s.Step();
  return static_cast<int>(s.Int(0));
}

int Store::EventCount() {
  std::lock_guard lock(read_mutex_);
  SqliteStmt s(*reader_, "SELECT COUNT(*) FROM events");
  s.Step();
  return static_cast<int>(s.Int(0));
}

std::string Store::ExportTsv() {
  std::lock_guard lock(read_mutex_);
  std::string out;
  for (const auto& c : ResponseLogColumns()) out += (out.empty() ? "" : "\t") + c;
  out += "\n";
  SqliteStmt s(*reader_,
               "SELECT r.participant, r.session, t.block, r.trial, t.condition, t.stimulus, "
               "t.vowel, t.audio_consonant, t.video_consonant, t.snr_db, r.response, r.correct, "
               "r.rt_ms, t.practice, r.presented_at, r.answered_at, r.rt_first_frame_ms "
               "FROM responses r JOIN trials t ON t.participant = r.participant AND t.session "
               "= r.session AND t.trial = r.trial JOIN participants p ON p.id = r.participant "
               "ORDER BY p.idx, t.position");
  // Fields are written as stored; labels, ids and timestamps never hold a tab or a newline
  // (the server refuses them), so no quoting is needed.
  while (s.Step()) {
    out += s.Text(0) + '\t' + s.Text(1) + '\t' + std::to_string(s.Int(2)) + '\t' +
           std::to_string(s.Int(3)) + '\t' + s.Text(4) + '\t' + s.Text(5) + '\t' + s.Text(6) +
           '\t' + s.Text(7) + '\t' + s.Text(8) + '\t' + core::FormatNumber(s.Double(9)) + '\t' +
           s.Text(10) + '\t' + std::to_string(s.Int(11)) + '\t' + OptionalNumber(s, 12) + '\t' +
           std::to_string(s.Int(13)) + '\t' + s.Text(14) + '\t' + s.Text(15) + '\t' +
           OptionalNumber(s, 16) + '\n';
  }
  return out;
}

void ExportResponseLog(Store& store, const std::filesystem::path& out) {
  core::PrepareOutputParent(out);
  core::WriteFileAtomically(out, store.ExportTsv());
}

}  // namespace plavis::experiment
