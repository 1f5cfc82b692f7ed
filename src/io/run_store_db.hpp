#pragma once
// Private to the run store (src/io/run_store*.cpp): the schema text shared by the writer and the
// readers (docs/run-store.md), over the SQLite layer of sqlite_db.hpp.
#include <sqlite3.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "sqlite_db.hpp"

namespace memsnav::io::runstore {

/// "MSNV": PRAGMA application_id of a run, so that a run is told from any other SQLite file.
inline constexpr std::int32_t kApplicationId = 0x4D534E56;

using sqlite::Db;
using sqlite::DbError;
using sqlite::Stmt;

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
