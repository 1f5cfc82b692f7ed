#pragma once
// Private to src/io: a thin RAII layer over the SQLite C API, shared by the run store
// (run_store_db.hpp) and the incident store.
#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace memsnav::io::sqlite {

/// Thrown by the helpers below; the callers turn it into the error their contract names (the run store:
/// InputError naming the file, ok = false for verify_run; the incident store: InputError when opening).
class DbError : public std::runtime_error {
 public:
  DbError(int code, const std::string& what) : std::runtime_error(what), code_(code) {}
  int code() const noexcept { return code_; }

 private:
  int code_;
};

class Db {
 public:
  /// flags: SQLITE_OPEN_* (never CREATE for readers, so a missing file is not created). context: put
  /// before every error message of this connection (e.g. "incident store FILE: "), empty for none.
  Db(const std::filesystem::path& path, int flags, std::string context = "") : context_(std::move(context)) {
    const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
    if (rc != SQLITE_OK) {
      const std::string msg = context_ + (db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc));
      sqlite3_close_v2(db_);
      db_ = nullptr;
      throw DbError(rc, msg);
    }
    sqlite3_extended_result_codes(db_, 1);
    // A reader (verify during a recording) may meet the writer's checkpoint or a WAL recovery: wait for
    // it rather than fail at once.
    sqlite3_busy_timeout(db_, 5000);
  }
  ~Db() { sqlite3_close_v2(db_); }
  Db(Db&& o) noexcept : db_(o.db_), context_(std::move(o.context_)) { o.db_ = nullptr; }
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
  Db& operator=(Db&&) = delete;
  sqlite3* get() const { return db_; }
  /// From now on, put `context` before every error message of this connection.
  void set_context(std::string context) { context_ = std::move(context); }
  /// Run SQL text without results; DbError with SQLite's message on failure.
  void exec(const std::string& sql) const {
    char* err = nullptr;
    const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err);
    if (rc != SQLITE_OK) {
      const std::string msg = context_ + (err ? err : sqlite3_errmsg(db_));
      sqlite3_free(err);
      throw DbError(rc, msg);
    }
  }
  [[noreturn]] void fail(int rc) const { throw DbError(rc, context_ + sqlite3_errmsg(db_)); }

 private:
  sqlite3* db_ = nullptr;
  std::string context_;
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
  // Binds return the statement, so that a row's parameters read as one expression.
  Stmt& bind(int i, std::int64_t v) { return check(sqlite3_bind_int64(st_, i, v)); }
  Stmt& bind(int i, double v) { return check(sqlite3_bind_double(st_, i, v)); }
  /// The double's 8 bytes as a BLOB (see run_store_db.hpp's column_value).
  Stmt& bind_bytes(int i, double v) { return check(sqlite3_bind_blob(st_, i, &v, sizeof v, SQLITE_TRANSIENT)); }
  Stmt& bind(int i, const std::string& v) {
    return check(sqlite3_bind_text(st_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  Stmt& bind_null(int i) { return check(sqlite3_bind_null(st_, i)); }
  std::int64_t int64(int col) const { return sqlite3_column_int64(st_, col); }
  double real(int col) const { return sqlite3_column_double(st_, col); }
  int type(int col) const { return sqlite3_column_type(st_, col); }
  bool is_null(int col) const { return type(col) == SQLITE_NULL; }
  std::string text(int col) const {
    const auto* p = sqlite3_column_text(st_, col);
    return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(st_, col)))
             : std::string();
  }

 private:
  Stmt& check(int rc) {
    if (rc != SQLITE_OK) db_->fail(rc);
    return *this;
  }
  const Db* db_;
  sqlite3_stmt* st_ = nullptr;
};

}  // namespace memsnav::io::sqlite
