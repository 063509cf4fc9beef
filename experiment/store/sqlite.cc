#include "experiment/store/sqlite.h"

#include "core/error.h"

namespace plavis::experiment {

namespace {

/// SQLITE_FULL (disk or quota full), SQLITE_IOERR_* (a failed write or fsync), SQLITE_BUSY /
/// SQLITE_LOCKED (another connection kept the lock past the busy timeout).
bool IsTransient(int code) {
  const int primary = code & 0xff;
  return primary == SQLITE_FULL || primary == SQLITE_IOERR || primary == SQLITE_BUSY ||
         primary == SQLITE_LOCKED;
}

[[noreturn]] void ThrowSqlite(int code, const std::string& message) {
  if (IsTransient(code)) throw StoreUnavailable(message);
  throw core::Error(message);
}

}  // namespace

void CheckSqlite(int code, sqlite3* db, const char* file, int line, int ok) {
  if (code == ok) return;
  const char* message = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(code);
  ThrowSqlite(code, std::string(file) + ":" + std::to_string(line) +
                        ": sqlite: " + (message != nullptr ? message : sqlite3_errstr(code)));
}

SqliteDb::SqliteDb(const std::filesystem::path& path) {
  sqlite3* raw = nullptr;
  const int code =
      sqlite3_open_v2(path.c_str(), &raw,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr);
  db_.reset(raw);  // sqlite3_open_v2 allocates a handle even on failure
  if (code != SQLITE_OK)
    throw core::InputError(path.string() + ": cannot open the SQLite database: " +
                           (raw != nullptr ? sqlite3_errmsg(raw) : sqlite3_errstr(code)));
  PLAVIS_SQLITE_CALL(get(), sqlite3_busy_timeout(get(), 5000));
}

void SqliteDb::Exec(const std::string& sql) {
  char* error = nullptr;
  const int code = sqlite3_exec(get(), sql.c_str(), nullptr, nullptr, &error);
  if (code != SQLITE_OK) {
    const std::string message = error != nullptr ? error : sqlite3_errstr(code);
    sqlite3_free(error);
    ThrowSqlite(code, "sqlite: " + message + " (in: " + sql.substr(0, 80) + ")");
  }
}

SqliteStmt::SqliteStmt(const SqliteDb& db, std::string_view sql) : db_(db.get()) {
  sqlite3_stmt* raw = nullptr;
  PLAVIS_SQLITE_CALL(
      db_, sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &raw, nullptr));
  stmt_.reset(raw);
}

SqliteStmt& SqliteStmt::Bind(int index, std::int64_t value) {
  PLAVIS_SQLITE_CALL(db_, sqlite3_bind_int64(stmt_.get(), index, value));
  return *this;
}

SqliteStmt& SqliteStmt::Bind(int index, double value) {
  PLAVIS_SQLITE_CALL(db_, sqlite3_bind_double(stmt_.get(), index, value));
  return *this;
}

SqliteStmt& SqliteStmt::Bind(int index, std::string_view value) {
  PLAVIS_SQLITE_CALL(db_, sqlite3_bind_text(stmt_.get(), index, value.data(),
                                            static_cast<int>(value.size()), SQLITE_TRANSIENT));
  return *this;
}

SqliteStmt& SqliteStmt::Bind(int index, const std::optional<double>& value) {
  return value ? Bind(index, *value) : BindNull(index);
}

SqliteStmt& SqliteStmt::BindText(int index, const std::optional<std::string>& value) {
  return value ? Bind(index, std::string_view(*value)) : BindNull(index);
}

SqliteStmt& SqliteStmt::BindNull(int index) {
  PLAVIS_SQLITE_CALL(db_, sqlite3_bind_null(stmt_.get(), index));
  return *this;
}

bool SqliteStmt::Step() {
  const int code = sqlite3_step(stmt_.get());
  if (code == SQLITE_ROW) return true;
  if (code == SQLITE_DONE) return false;
  CheckSqlite(code, db_, __FILE__, __LINE__);
  return false;
}

void SqliteStmt::Run() {
  while (Step()) {
  }
  Reset();
}

void SqliteStmt::Reset() {
  sqlite3_reset(stmt_.get());
  sqlite3_clear_bindings(stmt_.get());
}

std::int64_t SqliteStmt::Int(int column) const { return sqlite3_column_int64(stmt_.get(), column); }

double SqliteStmt::Double(int column) const { return sqlite3_column_double(stmt_.get(), column); }

std::optional<double> SqliteStmt::OptionalDouble(int column) const {
  if (IsNull(column)) return std::nullopt;
  return Double(column);
}

std::string SqliteStmt::Text(int column) const {
  const unsigned char* text = sqlite3_column_text(stmt_.get(), column);
  const int n = sqlite3_column_bytes(stmt_.get(), column);
  return text != nullptr ? std::string(reinterpret_cast<const char*>(text), n) : std::string();
}

bool SqliteStmt::IsNull(int column) const {
  return sqlite3_column_type(stmt_.get(), column) == SQLITE_NULL;
}

SqliteTransaction::SqliteTransaction(SqliteDb& db) : db_(db) { db_.Exec("BEGIN IMMEDIATE"); }

SqliteTransaction::~SqliteTransaction() {
  if (!done_) sqlite3_exec(db_.get(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void SqliteTransaction::Commit() {
  db_.Exec("COMMIT");
  done_ = true;
}

}  // namespace plavis::experiment
