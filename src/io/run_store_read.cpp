// Reading runs back: verify_run (never throws for a damaged file), read_run_events and the "rundb:"
// source. Opening read-write when allowed lets SQLite recover a run left by a crash (it replays the
// committed part of the WAL and drops the unfinished transaction); read-only media fall back to a
// read-only open.
//
// Migration rule (docs/run-store.md): PRAGMA user_version is the schema version. A newer memsnav reads
// every version from 1 to kRunStoreSchemaVersion through check_schema(), which knows what each version
// has; later versions only add (tables, columns with defaults, meta keys), so code for version N reads
// version M < N by leaving out what M lacks. Files are never migrated in place on reading.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "memsnav/core/error.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/io/run_store.hpp"
#include "memsnav/io/sources.hpp"
#include "run_store_db.hpp"

namespace memsnav::io {

namespace fs = std::filesystem;
using runstore::Db;
using runstore::DbError;
using runstore::Stmt;

namespace {

std::optional<Unit> unit_of_suffix(const std::string& s) {
  for (int u = 0; u <= static_cast<int>(Unit::T); ++u)
    if (unit_suffix(static_cast<Unit>(u)) == s) return static_cast<Unit>(u);
  return std::nullopt;
}

Db open_db(const fs::path& path) {
  try {
    return Db(path, SQLITE_OPEN_READWRITE);
  } catch (const DbError& e) {
    const int c = e.code() & 0xff;
    if (c != SQLITE_READONLY && c != SQLITE_CANTOPEN && c != SQLITE_PERM) throw;
  }
  return Db(path, SQLITE_OPEN_READONLY);
}

// What a run's schema holds, as read by check_schema.
struct Schema {
  int version = 0;
  Layout layout;
};

std::int64_t pragma_int(const Db& db, const char* pragma) {
  Stmt s(db, std::string("PRAGMA ") + pragma);
  return s.step() ? s.int64(0) : 0;
}

std::set<std::string> columns_of(const Db& db, const std::string& table) {
  Stmt s(db, "PRAGMA table_info(" + table + ")");
  std::set<std::string> out;
  while (s.step()) out.insert(s.text(1));
  return out;
}

// Checks that the file is a run of a version this build reads and returns its layout. Problems are
// returned as text (the callers make InputError or ok = false of them).
std::string check_schema(const Db& db, Schema& out) {
  const auto app_id = pragma_int(db, "application_id");
  if (app_id != runstore::kApplicationId) {
    return columns_of(db, "meta").empty() && columns_of(db, "samples").empty()
               ? "not a memsnav run (an SQLite database without the run tables)"
               : "not a memsnav run (application_id " + std::to_string(app_id) + ")";
  }
  out.version = static_cast<int>(pragma_int(db, "user_version"));
  if (out.version < 1) return "schema version " + std::to_string(out.version) + " is not a run schema";
  if (out.version > kRunStoreSchemaVersion)
    return "schema version " + std::to_string(out.version) + " was written by a newer memsnav (this build reads 1.." +
           std::to_string(kRunStoreSchemaVersion) + ")";
  // Version 1 tables and columns (a later version adds its own checks here, keyed on out.version).
  const std::vector<std::pair<std::string, std::vector<std::string>>> want = {
      {"meta", {"key", "value"}},
      {"channels", {"idx", "name", "unit"}},
      {"events", {"id", "t_ns", "kind", "detail"}},
      {"timing", {"id", "json"}},
      {"state", {"id", "complete", "samples", "first_t_ns", "last_t_ns"}},
      {"samples", {"t_ns", "seq", "saturated"}}};
  for (const auto& [table, cols] : want) {
    const auto have = columns_of(db, table);
    if (have.empty()) return "table " + table + " is missing";
    for (const auto& c : cols)
      if (!have.count(c)) return "column " + table + "." + c + " is missing";
  }
  Stmt ch(db, "SELECT idx, name, unit FROM channels ORDER BY idx");
  while (ch.step()) {
    if (ch.int64(0) != static_cast<std::int64_t>(out.layout.size()))
      return "channels are not numbered 0.." + std::to_string(out.layout.size());
    const auto unit = unit_of_suffix(ch.text(2));
    if (!unit) return "channel '" + ch.text(1) + "' has an unknown unit '" + ch.text(2) + "'";
    out.layout.channels.push_back({ch.text(1), *unit});
  }
  if (out.layout.channels.empty() || out.layout.size() > kMaxChannels)
    return "the run has " + std::to_string(out.layout.size()) + " channels (1.." + std::to_string(kMaxChannels) + " readable)";
  const auto samples = columns_of(db, "samples");
  for (std::size_t c = 0; c < out.layout.size(); ++c)
    if (!samples.count("c" + std::to_string(c))) return "column samples.c" + std::to_string(c) + " is missing";
  return "";
}

std::string samples_select(std::size_t channels) {
  std::string sql = "SELECT t_ns, seq, saturated";
  for (std::size_t c = 0; c < channels; ++c) sql += ", c" + std::to_string(c);
  return sql + " FROM samples ORDER BY t_ns";
}

// Opens a run for reading; InputError naming the file for anything that is not a readable run.
Db open_run(const fs::path& path, Schema& schema) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path.string(), 0, "", "no such run file");
  if (fs::is_directory(path, ec)) throw InputError(path.string(), 0, "", "is a directory, expected a run database");
  if (!looks_like_run_store(path)) throw InputError(path.string(), 0, "", "not a run database (no SQLite header)");
  try {
    Db db = open_db(path);
    const std::string problem = check_schema(db, schema);
    if (!problem.empty()) throw InputError(path.string(), 0, "", problem);
    return db;
  } catch (const DbError& e) {
    throw InputError(path.string(), 0, "", std::string("cannot read the run: SQLite: ") + e.what());
  }
}

// The samples of a run, streamed in time order (constant memory: one prepared statement).
class RunSource : public Source {
 public:
  RunSource(const fs::path& path, const SourceOptions& options)
      : path_(path.string()), db_(open_run(path, schema_)), time_(path_, "t_ns", options.time) {
    layout_ = schema_.layout;
    read_info(options);
    select_.emplace(db_, samples_select(layout_.size()));
  }
  const Layout& layout() const override { return layout_; }
  const RecordingInfo& info() const override { return info_; }
  const TimeAxisCheck* time_axis() const override { return &time_; }
  SourcePosition position() const override { return {path_, row_}; }
  std::size_t position_line() const override { return row_; }
  SourceStats stats() const override {
    SourceStats s = stats_;
    s.time_gaps = time_.gaps().size();
    s.duplicate_times = time_.duplicates();
    return s;
  }

  bool next(Frame& out) override {
    if (done_) return false;
    try {
      if (!select_->step()) {
        done_ = true;
        time_.finish();
        return false;
      }
    } catch (const DbError& e) {
      throw InputError(path_, row_ + 1, "", std::string("cannot read sample: SQLite: ") + e.what());
    }
    ++row_;
    sqlite3_stmt* st = select_->get();
    out.t_ns = sqlite3_column_int64(st, 0);
    out.seq = static_cast<std::uint64_t>(sqlite3_column_int64(st, 1));
    out.saturated = static_cast<std::uint32_t>(sqlite3_column_int64(st, 2));
    for (std::size_t c = 0; c < layout_.size(); ++c) {
      double v = 0.0;
      if (!runstore::column_value(st, static_cast<int>(c) + 3, v))
        throw InputError(path_, row_, layout_.channels[c].name, "stored value is not a number");
      if (!std::isfinite(v)) throw InputError(path_, row_, layout_.channels[c].name, "stored value is not finite");
      out.value[c] = v;
    }
    for (std::size_t c = layout_.size(); c < kMaxChannels; ++c) out.value[c] = 0.0;
    time_.push(out.t_ns, row_);
    if (stats_.frames > 0 && out.seq != prev_seq_ + 1) {
      ++stats_.sequence_gaps;
      if (out.seq > prev_seq_) stats_.dropped_frames += out.seq - prev_seq_ - 1;
    }
    prev_seq_ = out.seq;
    ++stats_.frames;
    return true;
  }

 private:
  void read_info(const SourceOptions& o) {
    info_.file = path_;
    info_.time_source = "column t_ns of the run";
    std::optional<int> run_bits;
    Stmt m(db_, "SELECT key, value FROM meta ORDER BY key");
    while (m.step()) {
      const std::string key = m.text(0), value = m.text(1);
      if (key == "profile") {
        info_.profile = value;
      } else if (key == "rate_hz") {
        char* end = nullptr;
        info_.rate_hz = std::strtod(value.c_str(), &end);
        if (end == value.c_str() || *end != '\0' || !(info_.rate_hz > 0))
          throw InputError(path_, 0, "rate_hz", "must be a number > 0, got '" + value + "'");
      } else if (key == "device") {
        info_.device = value;
      } else if (key != "schema_version") {
        if (key == "adc_bits") {
          const int b = std::atoi(value.c_str());
          if (b < 1 || b > 31 || std::to_string(b) != value)
            throw InputError(path_, 0, "adc_bits", "must be 1..31, got '" + value + "'");
          run_bits = b;
        }
        info_.extra.emplace_back(key, value);
      }
    }
    // As for the project's CSV recordings: the bits the caller knows (the test bed's) must agree.
    const std::optional<int> want = o.table_adc_bits ? o.table_adc_bits : (o.adc_bits > 0 ? std::optional<int>(o.adc_bits) : std::nullopt);
    if (run_bits && want && *run_bits != *want && layout_has_counts())
      throw InputError(path_, 0, "adc_bits",
                       "the run says " + std::to_string(*run_bits) + " bits but the test bed has " + std::to_string(*want));
    if (info_.device.empty()) info_.device = "rundb:" + path_;
    if (!info_.profile.empty() && o.check_profile && info_.profile != o.testbed) {
      try {
        (void)resolve_profile_path(info_.profile);
      } catch (const InputError&) {
        std::string known;
        for (const auto& p : list_profiles()) known += (known.empty() ? "" : ", ") + p;
        throw InputError(path_, 0, "profile", "unknown profile '" + info_.profile + "' (profiles: " + known + ")");
      }
    }
  }
  bool layout_has_counts() const {
    for (const auto& c : layout_.channels)
      if (c.unit == Unit::counts) return true;
    return false;
  }

  std::string path_;
  Schema schema_;
  Db db_;
  std::optional<Stmt> select_;
  Layout layout_;
  RecordingInfo info_;
  TimeAxisCheck time_;
  std::size_t row_ = 0;
  std::uint64_t prev_seq_ = 0;
  bool done_ = false;
};

// The sample walk of verify_run: types, finiteness, order, counts against the state row.
std::string check_samples(const Db& db, const Schema& schema, RunSummary& s) {
  Stmt st(db, "SELECT complete, samples, first_t_ns, last_t_ns FROM state WHERE id = 1");
  if (!st.step()) return "the state row is missing";
  s.complete = st.int64(0) == 1;
  const auto stated = static_cast<std::uint64_t>(st.int64(1));
  Stmt q(db, samples_select(schema.layout.size()));
  std::optional<std::int64_t> prev;
  std::string problem;
  while (q.step()) {
    const std::int64_t t = q.int64(0);
    if (prev && t <= *prev && problem.empty()) problem = "sample times not increasing at t_ns " + std::to_string(t);
    for (std::size_t c = 0; c < schema.layout.size() && problem.empty(); ++c) {
      double v = 0.0;
      if (!runstore::column_value(q.get(), static_cast<int>(c) + 3, v) || !std::isfinite(v))
        problem = "sample at t_ns " + std::to_string(t) + ": " + schema.layout.channels[c].name + " is not a finite number";
    }
    if (!prev) s.first_t_ns = t;
    s.last_t_ns = t;
    prev = t;
    ++s.samples;
  }
  if (!problem.empty()) return problem;
  if (stated != s.samples)
    return "the run records " + std::to_string(stated) + " committed samples but holds " + std::to_string(s.samples);
  if (s.samples > 0 && (st.type(2) == SQLITE_NULL || st.int64(2) != s.first_t_ns || st.int64(3) != s.last_t_ns))
    return "the time span recorded in the state row does not match the samples";
  return "";
}

}  // namespace

bool looks_like_run_store(const std::filesystem::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  std::ifstream f(path, std::ios::binary);
  char head[16] = {};
  if (!f.read(head, sizeof head)) return false;
  return std::memcmp(head, "SQLite format 3", 16) == 0;
}

RunSummary verify_run(const std::filesystem::path& path) {
  RunSummary s;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path.string(), 0, "", "no such run file");
  try {
    if (fs::is_directory(path, ec)) {
      s.problem = "is a directory, not a run database";
      return s;
    }
    if (fs::file_size(path, ec) == 0) {
      s.problem = "the file is empty (no SQLite header)";
      return s;
    }
    if (!looks_like_run_store(path)) {
      s.problem = "not an SQLite database (no SQLite header)";
      return s;
    }
    Db db = open_db(path);
    {
      Stmt ic(db, "PRAGMA integrity_check(10)");
      std::string first;
      while (ic.step())
        if (first.empty()) first = ic.text(0);
      if (first != "ok") {
        s.problem = "integrity check failed: " + first;
        return s;
      }
    }
    Schema schema;
    s.problem = check_schema(db, schema);
    s.schema_version = schema.version;
    if (!s.problem.empty()) return s;
    {
      Stmt m(db, "SELECT key, value FROM meta ORDER BY key");
      while (m.step()) s.meta.emplace_back(m.text(0), m.text(1));
      Stmt e(db, "SELECT count(*) FROM events");
      if (e.step()) s.events = static_cast<std::uint64_t>(e.int64(0));
      Stmt t(db, "SELECT json FROM timing WHERE id = 1");
      if (t.step()) s.timing_json = t.text(0);
    }
    s.problem = check_samples(db, schema, s);
    s.ok = s.problem.empty();
  } catch (const DbError& e) {
    s.ok = false;
    s.problem = std::string("SQLite: ") + e.what();
  } catch (const std::exception& e) {
    s.ok = false;
    s.problem = e.what();
  }
  return s;
}

std::vector<RunEvent> read_run_events(const std::filesystem::path& path) {
  Schema schema;
  Db db = open_run(path, schema);
  std::vector<RunEvent> out;
  try {
    Stmt q(db, "SELECT t_ns, kind, detail FROM events ORDER BY t_ns, id");
    while (q.step()) out.push_back({q.int64(0), q.text(1), q.text(2)});
  } catch (const DbError& e) {
    throw InputError(path.string(), 0, "", std::string("cannot read the events: SQLite: ") + e.what());
  }
  return out;
}

std::vector<RunEvent> read_run_events(const std::filesystem::path& path, const std::string& kind, std::uint64_t from_seq,
                                      std::uint64_t to_seq) {
  constexpr auto kMaxI64 = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  Schema schema;
  Db db = open_run(path, schema);
  std::vector<RunEvent> out;
  try {
    // json_extract (SQLite's JSON functions): a scan of the run's events, a few thousand per hour.
    Stmt q(db,
           "SELECT t_ns, kind, detail FROM events WHERE kind = ?1 AND json_valid(detail) AND "
           "json_type(detail, '$.seq') = 'integer' AND json_extract(detail, '$.seq') BETWEEN ?2 AND ?3 "
           "ORDER BY json_extract(detail, '$.seq'), id");
    q.bind(1, kind);
    q.bind(2, static_cast<std::int64_t>(std::min<std::uint64_t>(from_seq, kMaxI64)));
    q.bind(3, static_cast<std::int64_t>(std::min<std::uint64_t>(to_seq, kMaxI64)));
    while (q.step()) out.push_back({q.int64(0), q.text(1), q.text(2)});
  } catch (const DbError& e) {
    throw InputError(path.string(), 0, "", std::string("cannot read the events: SQLite: ") + e.what());
  }
  return out;
}

std::unique_ptr<Source> open_run_source(const std::filesystem::path& path, const SourceOptions& options) {
  return std::make_unique<RunSource>(path, options);
}

std::unique_ptr<Source> open_run_source(const std::filesystem::path& path) {
  SourceOptions o;  // neutral: no test bed to agree with, no profile check
  o.adc_bits = 0;
  o.check_profile = false;
  return open_run_source(path, o);
}

}  // namespace memsnav::io
