#pragma once
// Private to the run store (src/io/run_store*.cpp): a thin RAII layer over the SQLite C API and the
// schema text shared by the writer and the readers. docs/run-store.md describes the schema.
#include <sqlite3.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace memsnav::io::runstore {

/// "MSNV": PRAGMA application_id of a run, so that a run is told from any other SQLite file.
inline constexpr std::int32_t kApplicationId = 0x4D534E56;

/// Thrown by the helpers below; the callers turn it into the error their contract names
/// (std::runtime_error naming the file for the writer, ok = false for verify_run, InputError for readers).
class DbError : public std::runtime_error {
 public:
  DbError(int code, const std::string& what) : std::runtime_error(what), code_(code) {}
  int code() const noexcept { return code_; }

 private:
  int code_;
};

class Db {
 public:
  /// flags: SQLITE_OPEN_* (never CREATE for readers, so a missing file is not created).
  Db(const std::filesystem::path& path, int flags) {
    const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
    if (rc != SQLITE_OK) {
      const std::string msg = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
      sqlite3_close_v2(db_);
      db_ = nullptr;
      throw DbError(rc, msg);
    }
    sqlite3_extended_result_codes(db_, 1);
  }
  ~Db() { sqlite3_close_v2(db_); }
  Db(Db&& o) noexcept : db_(o.db_) { o.db_ = nullptr; }
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
  Db& operator=(Db&&) = delete;
  sqlite3* get() const { return db_; }
  /// Run SQL text without results; DbError with SQLite's message on failure.
  void exec(const std::string& sql) const {
    char* err = nullptr;
    const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err);
    if (rc != SQLITE_OK) {
      const std::string msg = err ? err : sqlite3_errmsg(db_);
      sqlite3_free(err);
      throw DbError(rc, msg);
    }
  }
  [[noreturn]] void fail(int rc) const { throw DbError(rc, sqlite3_errmsg(db_)); }

 private:
  sqlite3* db_ = nullptr;
};

class Stmt {
 public:
  Stmt(const Db& db, std::string_view sql) : db_(&db) {
    const int rc = sqlite3_prepare_v3(db.get(), sql.data(), static_cast<int>(sql.size()), SQLITE_PREPARE_PERSISTENT,
                                      &st_, nullptr);
    if (rc != SQLITE_OK) db.fail(rc);
  }
  ~Stmt() { sqlite3_finalize(st_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  sqlite3_stmt* get() const { return st_; }
  /// True when a row is ready, false when done; DbError otherwise.
  bool step() {
    const int rc = sqlite3_step(st_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    db_->fail(rc);
  }
  void reset() {
    sqlite3_reset(st_);
    sqlite3_clear_bindings(st_);
  }
  void bind(int i, std::int64_t v) { check(sqlite3_bind_int64(st_, i, v)); }
  void bind(int i, double v) { check(sqlite3_bind_double(st_, i, v)); }
  /// The double's 8 bytes as a BLOB (see column_value).
  void bind_bytes(int i, double v) { check(sqlite3_bind_blob(st_, i, &v, sizeof v, SQLITE_TRANSIENT)); }
  void bind(int i, const std::string& v) {
    check(sqlite3_bind_text(st_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  std::int64_t int64(int col) const { return sqlite3_column_int64(st_, col); }
  double real(int col) const { return sqlite3_column_double(st_, col); }
  int type(int col) const { return sqlite3_column_type(st_, col); }
  std::string text(int col) const {
    const auto* p = sqlite3_column_text(st_, col);
    return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(st_, col)))
             : std::string();
  }

 private:
  void check(int rc) const {
    if (rc != SQLITE_OK) db_->fail(rc);
  }
  const Db* db_;
  sqlite3_stmt* st_ = nullptr;
};

/// A channel value of a samples row: REAL or INTEGER, or the 8-byte BLOB of an IEEE double that SQLite
/// would not keep exactly in a REAL column (-0.0, which it stores as the integer 0). False for anything
/// else (a damaged row).
inline bool column_value(sqlite3_stmt* st, int col, double& out) {
  switch (sqlite3_column_type(st, col)) {
    case SQLITE_FLOAT:
    case SQLITE_INTEGER: out = sqlite3_column_double(st, col); return true;
    case SQLITE_BLOB:
      if (sqlite3_column_bytes(st, col) != static_cast<int>(sizeof(double))) return false;
      std::memcpy(&out, sqlite3_column_blob(st, col), sizeof(double));
      return true;
    default: return false;
  }
}

/// Schema v1 without the samples table (its channel columns depend on the layout: samples_sql()).
inline constexpr const char* kSchemaV1 = R"sql(
CREATE TABLE meta (key TEXT PRIMARY KEY NOT NULL, value TEXT NOT NULL) WITHOUT ROWID;
CREATE TABLE channels (idx INTEGER PRIMARY KEY, name TEXT NOT NULL, unit TEXT NOT NULL);
CREATE TABLE events (id INTEGER PRIMARY KEY, t_ns INTEGER NOT NULL, kind TEXT NOT NULL,
                     detail TEXT NOT NULL DEFAULT '{}');
CREATE TABLE timing (id INTEGER PRIMARY KEY CHECK (id = 1), json TEXT NOT NULL);
CREATE TABLE state (id INTEGER PRIMARY KEY CHECK (id = 1), complete INTEGER NOT NULL,
                    samples INTEGER NOT NULL, first_t_ns INTEGER, last_t_ns INTEGER);
)sql";

/// CREATE TABLE samples with one REAL column c0 .. c{n-1} per channel.
inline std::string samples_sql(std::size_t channels) {
  std::string s = "CREATE TABLE samples (t_ns INTEGER PRIMARY KEY, seq INTEGER NOT NULL, saturated INTEGER NOT NULL";
  for (std::size_t c = 0; c < channels; ++c) s += ", c" + std::to_string(c) + " REAL NOT NULL";
  s += ");";
  return s;
}

}  // namespace memsnav::io::runstore
