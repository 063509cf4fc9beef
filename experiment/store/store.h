#pragma once
// The durable store of an experiment (docs/EXPERIMENT.md, "The store"): participants, their plans
// drawn once at creation, their responses and the page's events, in one SQLite file in WAL mode
// with synchronous = FULL, so that a response is on disk before the server acknowledges it.
// Answers that arrive together are committed together (group commit): one
// transaction and one fsync for every answer waiting when the previous commit ends, and none
// is acknowledged before its commit has returned. Reads go through a second connection, so
// they never wait for a commit's fsync (WAL: readers see every committed transaction).
// docs/EXPERIMENT.md gives the schema.

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/json.h"
#include "experiment/design/experiment_design.h"
#include "experiment/store/sqlite.h"

namespace plavis::experiment {

/// A participant as stored.
struct Participant {
  std::string id;     ///< "p0001", or "sim-0001" for a virtual participant
  std::string token;  ///< the secret of their API calls (32 hex digits)
  int index = 0;      ///< 1-based creation rank, shared by real and virtual participants
  std::string language;
  std::string created_at;
  bool simulated = false;
};

/// A trial of a participant's stored plan.
struct StoredTrial {
  int position = 0;
  std::string session;
  int session_index = 0;
  int block = 0;
  int trial = 0;
  bool practice = false;
  Stimulus stimulus;
};

/// What the page sends for a trial (the contract's POST /api/responses).
struct ResponseInput {
  std::string session;
  int trial = 0;
  std::string response;
  std::optional<double> rt_ms;
  std::optional<double> rt_first_frame_ms;
  std::string presented_at;
  std::string answered_at;
};

/// The outcome of Store::Submit.
enum class SubmitStatus {
  kStored,        ///< new response, committed
  kDuplicate,     ///< the same response for this trial was already stored: nothing written
  kConflict,      ///< the trial has another response already: nothing written (HTTP 409)
  kUnknownTrial,  ///< no such (session, trial) in the participant's plan (HTTP 400)
  kOutOfOrder,    ///< not the participant's first unanswered trial (HTTP 400)
};

/// Answered and planned trials of a participant.
struct ProgressCount {
  int done = 0;
  int total = 0;
};

/// Current time as ISO 8601 UTC with milliseconds ("2026-12-13T16:40:00.123Z").
std::string NowIso8601();

/// The columns of the response log, in order (FORMATS.md "Response log" + rt_first_frame_ms).
const std::vector<std::string>& ResponseLogColumns();

/// How the writes (answers, creations, events) were committed since the store was opened
/// (group commit): `writes` calls in `commits` transactions.
struct CommitCounts {
  std::int64_t commits = 0;
  std::int64_t writes = 0;
};

/// The store. Thread-safe: a writing connection under one mutex (SQLite serialises writers
/// anyway), a reading connection under another.
class Store {
 public:
  /// Opens or creates the database, sets WAL + synchronous = FULL and creates the schema (a
  /// version-1 store is migrated to version 2, its data kept). Throws InputError naming the
  /// file, and leaves the file as it is, when it cannot be opened, is not a plavis store, is
  /// an empty file, or fails SQLite's quick_check (truncated, overwritten).
  explicit Store(const std::filesystem::path& path);

  /// Creates a participant with the next index and stores their plan (PlanParticipant), in one
  /// transaction (grouped with concurrent writes, as Submit's). `token` must be unique (the server
  /// draws 128 random bits). With an `idempotency_key` (the page's, stored with the participant), a
  /// participant already created with that key is returned instead and nothing is written: a
  /// retried creation makes no second participant. `*created` (when given) tells which happened.
  Participant CreateParticipant(const ExperimentDesign& design, const StimulusSet& set,
                                const std::string& language, bool simulated,
                                const std::string& token, const std::string& idempotency_key = {},
                                bool* created = nullptr);
  std::optional<Participant> FindByToken(const std::string& token);
  std::vector<Participant> Participants();

  /// The participant's plan in answering order.
  std::vector<StoredTrial> Plan(const std::string& participant);
  /// The first unanswered trial (the resume point), or nullopt when every trial is answered.
  std::optional<StoredTrial> NextTrial(const std::string& participant);
  ProgressCount Progress(const std::string& participant);

  /// Stores a response, committed (fsync) before returning; idempotent on (participant,
  /// session, trial) as SubmitStatus says. `correct` is computed from the stimulus's audio
  /// consonant. The response label is not checked here (the server checks it against the
  /// design's buttons). Concurrent calls are grouped: the first caller commits its answer;
  /// those that arrive meanwhile wait, and the first of them commits all of them in one
  /// transaction, each answer in its own savepoint (a failed answer does not fail the others),
  /// in their order of arrival. A failed commit (disk full: StoreUnavailable) fails every answer
  /// of its transaction, none of which is then stored.
  SubmitStatus Submit(const std::string& participant, const ResponseInput& input,
                      const std::string& received_at);
  CommitCounts commit_counts();

  /// Stores a page event (stall, error, play, visibility, ...).
  void AddEvent(const std::string& participant, const std::string& kind, const std::string& detail,
                const std::string& at, const std::string& received_at);

  int ResponseCount();
  int EventCount();

  /// The response log (tidy TSV, header first): one row per answered trial, participants in
  /// creation order, trials in answering order. Empty rt fields for missing times.
  std::string ExportTsv();

 private:
  struct PendingWrite;
  /// Runs `write` on the writing connection inside a transaction and returns once that
  /// transaction is committed (fsynced): the group commit. Writes that arrive while a commit
  /// runs wait, and the first of them commits all of them in one transaction, in their order of
  /// arrival, each in its own savepoint (an exception rolls back its own write only, and is
  /// rethrown to its caller). A failed commit (StoreUnavailable) fails every write of its
  /// transaction, none of which is stored.
  void Write(std::function<void()> write);
  /// Commits `batch` in one transaction (under mutex_); never throws: each write gets its error.
  void CommitBatch(const std::vector<PendingWrite*>& batch);
  /// One answer inside the open transaction.
  SubmitStatus SubmitInTransaction(const std::string& participant, const ResponseInput& input,
                                   const std::string& received_at);
  /// One creation inside the open transaction: false (and `p` the existing participant) for a
  /// retried creation with a known idempotency key.
  bool InsertParticipant(const ExperimentDesign& design, const StimulusSet& set,
                         const std::string& language, bool simulated, const std::string& token,
                         const std::string& idempotency_key, Participant& p);

  std::mutex mutex_;  // the writing connection
  SqliteDb db_;
  std::mutex read_mutex_;  // the reading connection
  std::optional<SqliteDb> reader_;
  // Group commit: the writes waiting for a commit, and whether one is running.
  std::mutex queue_mutex_;
  std::condition_variable committed_;
  std::vector<PendingWrite*> queue_;
  bool committing_ = false;
  CommitCounts counts_;
};

/// Writes `store`'s response log to `out` atomically (core::AtomicFile).
void ExportResponseLog(Store& store, const std::filesystem::path& out);

}  // namespace plavis::experiment
