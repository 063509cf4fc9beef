#pragma once
// A thin RAII layer over SQLite's C API (STYLE.md 5, after COLMAP's SQLITE3_CALL): the
// connection and the prepared statements are owned by unique_ptr with their finalisers, and
// every call that can fail is checked by one macro that records the file and line.

#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "core/error.h"

namespace plavis::experiment {

/// The store cannot write or read now (the disk is full or failing, SQLITE_FULL / SQLITE_IOERR,
/// or the database is locked past the busy timeout): nothing of the failed call was stored, and
/// the same call may succeed later. The server answers 503.
class StoreUnavailable : public core::Error {
 public:
  using core::Error::Error;
};

/// Throws core::Error("<file>:<line>: sqlite: <message>") when `code` is not `ok` (SQLITE_OK
/// unless told otherwise); StoreUnavailable for the transient codes above.
void CheckSqlite(int code, sqlite3* db, const char* file, int line, int ok = SQLITE_OK);
#define PLAVIS_SQLITE_CALL(db, expr) \
  ::plavis::experiment::CheckSqlite((expr), (db), __FILE__, __LINE__)

struct SqliteCloser {
  void operator()(sqlite3* db) const { sqlite3_close_v2(db); }
};
struct SqliteFinalizer {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};

/// A connection. Open() creates the file if needed.
class SqliteDb {
 public:
  explicit SqliteDb(const std::filesystem::path& path);
  sqlite3* get() const { return db_.get(); }
  /// Runs one or more statements without results.
  void Exec(const std::string& sql);

 private:
  std::unique_ptr<sqlite3, SqliteCloser> db_;
};

/// A prepared statement with 1-based binds and 0-based columns; Reset() makes it reusable.
class SqliteStmt {
 public:
  SqliteStmt(const SqliteDb& db, std::string_view sql);
  SqliteStmt& Bind(int index, std::int64_t value);
  SqliteStmt& Bind(int index, double value);
  SqliteStmt& Bind(int index, std::string_view value);
  SqliteStmt& Bind(int index, const std::optional<double>& value);           ///< NULL when absent
  SqliteStmt& BindText(int index, const std::optional<std::string>& value);  ///< NULL when absent
  SqliteStmt& BindNull(int index);
  /// Steps once: true when a row is available, false when done. Throws on error.
  bool Step();
  /// Steps a statement that returns no row.
  void Run();
  void Reset();

  std::int64_t Int(int column) const;
  double Double(int column) const;
  std::optional<double> OptionalDouble(int column) const;
  std::string Text(int column) const;
  bool IsNull(int column) const;

 private:
  sqlite3* db_;
  std::unique_ptr<sqlite3_stmt, SqliteFinalizer> stmt_;
};

/// BEGIN IMMEDIATE … COMMIT: rolled back by the destructor unless Commit() ran.
class SqliteTransaction {
 public:
  explicit SqliteTransaction(SqliteDb& db);
  ~SqliteTransaction();
  SqliteTransaction(const SqliteTransaction&) = delete;
  SqliteTransaction& operator=(const SqliteTransaction&) = delete;
  void Commit();

 private:
  SqliteDb& db_;
  bool done_ = false;
};

}  // namespace plavis::experiment
