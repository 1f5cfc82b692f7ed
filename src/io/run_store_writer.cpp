// RunStoreWriter: frames go straight into an open SQLite transaction (so the data in flight sits in
// SQLite's page cache, not in a second buffer of ours) and the transaction is committed when it spans
// max_in_flight_ns of data time or holds max_in_flight_frames. WAL + synchronous=FULL: COMMIT returns
// after the WAL is fsync'ed, so on_commit reports only what survives a power cut (NORMAL would make
// commits atomic but not durable, and the `committed N` promise would be a lie after a power loss).
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "memsnav/core/error.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/run_store.hpp"
#include "run_store_db.hpp"

#ifndef MEMSNAV_VERSION
#define MEMSNAV_VERSION "unknown"
#endif

namespace memsnav::io {

namespace fs = std::filesystem;
using runstore::Db;
using runstore::DbError;
using runstore::Stmt;

namespace {
// An integer-valued double (counts) takes 1-3 bytes in a REAL column instead of 8 (SQLite stores it as an
// integer and hands it back as the same double); binding it as an integer says so directly. -0.0 would
// come back as +0.0 that way, so it goes in as its 8 bytes (column_value in run_store_db.hpp).
bool bind_as_integer(double v) { return v == std::floor(v) && std::fabs(v) < 140737488355328.0 && !std::signbit(v); }
bool negative_zero(double v) { return v == 0.0 && std::signbit(v); }

constexpr const char* kCreatingTag = ".creating-";

// RUN.db.creating-PID.N: the pid tells a leftover of a dead process from a creation in progress, N two
// writers of one process.
fs::path creation_name(const fs::path& run) {
  static std::atomic<unsigned> counter{0};
  return fs::path(run.string() + kCreatingTag + std::to_string(::getpid()) + "." + std::to_string(counter++));
}

void remove_with_journals(const fs::path& p) {
  if (p.empty()) return;
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(p.string() + suffix, ec);
}

// Removes RUN.db.creating-PID.* files (and their journals) left by processes that no longer exist: a
// creation killed before its rename. Files of a live pid (another writer, or one whose pid is not ours
// to signal) and anything not matching the pattern are left alone; failures are ignored (a leftover
// is harmless: nothing reads it).
void remove_stale_creations(const fs::path& run) {
  const std::string prefix = run.filename().string() + kCreatingTag;
  const fs::path dir = run.parent_path().empty() ? fs::path(".") : run.parent_path();
  std::error_code ec;
  std::vector<fs::path> stale;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    std::size_t i = prefix.size();
    long long pid = 0;
    while (i < name.size() && name[i] >= '0' && name[i] <= '9' && pid < 1'000'000'000) pid = pid * 10 + (name[i++] - '0');
    if (i == prefix.size() || i >= name.size() || name[i] != '.' || pid <= 0) continue;
    const auto p = static_cast<pid_t>(pid);
    if (p == ::getpid()) continue;
    if (::kill(p, 0) == 0 || errno != ESRCH) continue;
    stale.push_back(it->path());
  }
  for (const auto& p : stale) fs::remove(p, ec);
}

std::string hint(int code) {
  switch (code & 0xff) {
    case SQLITE_FULL: return " (the disk is full)";
    case SQLITE_IOERR: return " (I/O error: was the card or disk removed?)";
    case SQLITE_READONLY: return " (the file or its folder is read-only)";
    case SQLITE_CANTOPEN: return " (cannot open the file: folder missing or no permission?)";
    default: return "";
  }
}
}  // namespace

struct RunStoreWriter::Impl {
  fs::path path;
  fs::path temp;        // the name the run is built under (creation_name)
  bool placed = false;  // renamed to `path`: from here on the file at `path` is ours
  RunStoreOptions options;
  std::optional<Db> db;
  std::optional<Stmt> insert_sample, insert_event, put_meta, put_timing, put_state;
  std::size_t channels = 0;
  std::vector<bool> counts_channel;
  std::vector<std::string> channel_names;
  std::vector<std::pair<std::string, std::string>> meta_before_open;
  std::vector<RunEvent> events_before_open;
  std::optional<std::string> timing_before_open;
  enum class State { created, open, done, failed } state = State::created;
  std::string failure;  // the write failure (without the path), repeated by later calls
  // A full disk, a removed card, a folder without write permission: the machine's state, not a defect
  // of the program, so an InputError naming the run file (exit 2 from the CLI, not 70).
  [[noreturn]] void throw_failure() const { throw InputError(path.string(), 0, "", failure); }
  bool in_txn = false;
  std::optional<std::int64_t> txn_first_t_ns;  // first sample time of the open transaction
  std::size_t pending = 0;       // samples in the open transaction
  std::uint64_t committed = 0;   // samples committed
  std::optional<std::int64_t> first_t_ns, last_t_ns;

  [[noreturn]] void fail(const std::string& doing, const DbError& e) {
    if (db && !sqlite3_get_autocommit(db->get())) sqlite3_exec(db->get(), "ROLLBACK", nullptr, nullptr, nullptr);
    in_txn = false;
    pending = 0;
    state = State::failed;
    failure = doing + " failed: SQLite: " + e.what() + hint(e.code()) + "; the " + std::to_string(committed) +
              " samples committed before stay readable";
    throw_failure();
  }
  void check_usable(const char* what) const {
    if (state == State::failed) throw_failure();
    if (state == State::done) throw std::invalid_argument(std::string("RunStoreWriter: ") + what + " after close");
  }
  void begin() {
    if (in_txn) return;
    db->exec("BEGIN IMMEDIATE");
    in_txn = true;
    pending = 0;
  }
  void write_state(bool complete) {
    auto& s = *put_state;
    s.reset();
    s.bind(1, static_cast<std::int64_t>(complete ? 1 : 0));
    s.bind(2, static_cast<std::int64_t>(committed + pending));
    if (first_t_ns) s.bind(3, *first_t_ns);
    if (last_t_ns) s.bind(4, *last_t_ns);
    s.step();
  }
  std::uint64_t commit(bool complete = false) {
    if (!in_txn && !complete) return committed;
    try {
      begin();
      write_state(complete);
      db->exec("COMMIT");
    } catch (const DbError& e) {
      fail("commit", e);
    }
    in_txn = false;
    txn_first_t_ns.reset();
    committed += pending;
    pending = 0;
    if (options.on_commit) options.on_commit(committed);
    return committed;
  }
  void meta(const std::string& key, const std::string& value) {
    auto& s = *put_meta;
    s.reset();
    s.bind(1, key);
    s.bind(2, value);
    s.step();
  }
  void event(const RunEvent& e) {
    auto& s = *insert_event;
    s.reset();
    s.bind(1, e.t_ns);
    s.bind(2, e.kind);
    s.bind(3, e.detail_json.empty() ? std::string("{}") : e.detail_json);
    s.step();
  }
  void timing(const std::string& json) {
    auto& s = *put_timing;
    s.reset();
    s.bind(1, json);
    s.step();
  }
  void create(const Layout& layout, const RecordingInfo& info);
  void prepare();  // the statements, on *db
  void release();  // finalizes them (before the connection closes)
  void finish(bool complete);
};

// The run is built under a temporary name beside it (creation_name) and renamed into place only when
// it is a whole run, so a kill or power cut at any moment of the creation leaves either no RUN.db or a
// valid empty one, never a file without tables. SQLite derives the journal names from the database
// path (NAME-wal, NAME-shm), so nothing may be renamed while the temporary still has them: the schema
// is committed through the temporary's WAL, checkpointed into the main file, and the connection closed
// (SQLite then deletes the -wal and -shm); only a lone, fsync'ed file is renamed. The database header
// keeps WAL mode, so the run needs no write to become a WAL database again when it is reopened.
void RunStoreWriter::Impl::create(const Layout& layout, const RecordingInfo& info) {
  temp = creation_name(path);
  remove_stale_creations(path);
  remove_with_journals(temp);  // only a dead process with our pid (an earlier boot) can have left it
  db.emplace(temp, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  // journal_mode cannot change inside a transaction: first WAL, then the whole schema in one commit.
  {
    Stmt wal(*db, "PRAGMA journal_mode=WAL");
    if (!wal.step() || wal.text(0) != "wal") throw DbError(SQLITE_ERROR, "cannot switch the database to WAL mode");
  }
  db->exec("PRAGMA synchronous=FULL");
  db->exec("BEGIN IMMEDIATE");
  db->exec("PRAGMA application_id=" + std::to_string(runstore::kApplicationId) +
           "; PRAGMA user_version=" + std::to_string(kRunStoreSchemaVersion));
  db->exec(runstore::kSchemaV1);
  db->exec(runstore::samples_sql(channels));
  prepare();
  {
    Stmt ch(*db, "INSERT INTO channels (idx, name, unit) VALUES (?1, ?2, ?3)");
    for (std::size_t c = 0; c < channels; ++c) {
      ch.reset();
      ch.bind(1, static_cast<std::int64_t>(c));
      ch.bind(2, layout.channels[c].name);
      ch.bind(3, std::string(unit_suffix(layout.channels[c].unit)));
      ch.step();
    }
  }
  meta("schema_version", std::to_string(kRunStoreSchemaVersion));
  meta("software_version", std::string("memsnav ") + MEMSNAV_VERSION);
  if (!info.profile.empty()) meta("profile", info.profile);
  if (info.rate_hz > 0) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", info.rate_hz);
    meta("rate_hz", buf);
  }
  if (!info.device.empty()) meta("device", info.device);
  for (const auto& [k, v] : info.extra)
    if (!(k == "adc_bits" && options.adc_bits)) meta(k, v);
  if (options.adc_bits) meta("adc_bits", std::to_string(*options.adc_bits));
  for (const auto& [k, v] : meta_before_open) meta(k, v);
  for (const auto& e : events_before_open) event(e);
  if (timing_before_open) timing(*timing_before_open);
  write_state(false);
  db->exec("COMMIT");
  release();
  db->exec("PRAGMA wal_checkpoint(TRUNCATE)");
  db.reset();  // the last connection: SQLite checkpoints again and deletes NAME-wal and NAME-shm
  std::error_code ec;
  for (const char* suffix : {"-wal", "-shm", "-journal"})
    if (fs::exists(temp.string() + suffix, ec))
      throw DbError(SQLITE_ERROR, "SQLite left " + temp.string() + suffix + " after closing the new run");
  fsync_file(temp);
  fsync_parent_directory(temp);
  if (!rename_no_replace(temp, path))
    throw InputError(path.string(), 0, "", "already exists (a run is never overwritten: choose a new file name)");
  placed = true;
  fsync_parent_directory(path);
  db.emplace(path, SQLITE_OPEN_READWRITE);
  {
    Stmt mode(*db, "PRAGMA journal_mode");
    if (!mode.step() || mode.text(0) != "wal") throw DbError(SQLITE_ERROR, "the new run is not in WAL mode");
  }
  db->exec("PRAGMA synchronous=FULL");
  prepare();
  meta_before_open.clear();
  events_before_open.clear();
  timing_before_open.reset();
}

void RunStoreWriter::Impl::prepare() {
  put_meta.emplace(*db, "INSERT OR REPLACE INTO meta (key, value) VALUES (?1, ?2)");
  insert_event.emplace(*db, "INSERT INTO events (t_ns, kind, detail) VALUES (?1, ?2, ?3)");
  put_timing.emplace(*db, "INSERT OR REPLACE INTO timing (id, json) VALUES (1, ?1)");
  put_state.emplace(*db,
                    "INSERT OR REPLACE INTO state (id, complete, samples, first_t_ns, last_t_ns) VALUES (1, ?1, ?2, ?3, ?4)");
  std::string sql = "INSERT INTO samples VALUES (?1, ?2, ?3";
  for (std::size_t c = 0; c < channels; ++c) sql += ", ?" + std::to_string(c + 4);
  insert_sample.emplace(*db, sql + ")");
}

void RunStoreWriter::Impl::release() {
  insert_sample.reset();
  insert_event.reset();
  put_meta.reset();
  put_timing.reset();
  put_state.reset();
}

void RunStoreWriter::Impl::finish(bool complete) {
  if (state != State::open) return;
  commit(complete);
  state = State::done;
  // A finished run becomes one self-contained file (rollback journal mode), so it can be copied off the
  // card or read from read-only media; an unfinished one keeps its WAL for the next opener to recover.
  try {
    release();
    if (complete) db->exec("PRAGMA wal_checkpoint(TRUNCATE); PRAGMA journal_mode=DELETE");
  } catch (const DbError&) {
    // The data is committed in the WAL either way; leaving WAL mode is a convenience.
  }
  db.reset();
}

RunStoreWriter::RunStoreWriter(std::filesystem::path path, RunStoreOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = std::move(path);
  impl_->options = std::move(options);
  if (impl_->options.adc_bits && (*impl_->options.adc_bits < 1 || *impl_->options.adc_bits > 31))
    throw std::invalid_argument("RunStoreWriter: adc_bits must be 1..31");
  if (impl_->options.max_in_flight_frames == 0) throw std::invalid_argument("RunStoreWriter: max_in_flight_frames must be > 0");
}

RunStoreWriter::~RunStoreWriter() {
  try {
    abort();
  } catch (...) {
    // A destructor cannot report; what was committed before stays readable.
  }
}

void RunStoreWriter::open(const Layout& layout, const RecordingInfo& info) {
  auto& m = *impl_;
  if (m.state != Impl::State::created) throw std::logic_error("RunStoreWriter: open twice");
  if (m.path.empty()) throw InputError("<run>", 0, "", "empty run file name");
  if (layout.channels.empty()) throw std::invalid_argument("RunStoreWriter: no channels");
  if (layout.channels.size() > kMaxChannels) throw std::invalid_argument("RunStoreWriter: too many channels");
  for (std::size_t c = 0; c < layout.channels.size(); ++c) {
    if (layout.channels[c].name.empty()) throw std::invalid_argument("RunStoreWriter: channel without a name");
    for (std::size_t d = 0; d < c; ++d)
      if (layout.channels[d].name == layout.channels[c].name)
        throw std::invalid_argument("RunStoreWriter: duplicate channel '" + layout.channels[c].name + "'");
  }
  std::error_code ec;
  if (fs::exists(m.path, ec))
    throw InputError(m.path.string(), 0, "", "already exists (a run is never overwritten: choose a new file name)");
  m.channels = layout.channels.size();
  for (const auto& c : layout.channels) {
    m.counts_channel.push_back(c.unit == Unit::counts);
    m.channel_names.push_back(c.name);
  }
  // Whatever fails, nothing half-made stays: the temporary always goes, the run only once it is ours
  // (it holds no samples yet). A name taken meanwhile by another writer is refused as above.
  const auto undo = [&m] {
    m.release();
    m.db.reset();
    remove_with_journals(m.temp);
    if (m.placed) remove_with_journals(m.path);
    m.state = Impl::State::failed;
  };
  try {
    m.create(layout, info);
  } catch (const DbError& e) {
    undo();
    // SQLite says only "unable to open database file": name the usual cause when it is the folder.
    const fs::path folder = m.path.has_parent_path() ? m.path.parent_path() : fs::path(".");
    const bool unwritable = (e.code() & 0xff) == SQLITE_CANTOPEN && ::access(folder.c_str(), W_OK) != 0 && errno == EACCES;
    m.failure = std::string("cannot create the run: SQLite: ") + e.what() +
                (unwritable ? " (permission denied: the folder " + folder.string() + " is not writable by this user)"
                            : hint(e.code()));
    m.throw_failure();
  } catch (const std::system_error& e) {
    undo();
    m.failure = std::string("cannot create the run: ") + e.what();
    m.throw_failure();
  } catch (...) {
    undo();
    m.failure = "cannot create the run";
    throw;
  }
  m.state = Impl::State::open;
}

void RunStoreWriter::write(const Frame& f) {
  auto& m = *impl_;
  m.check_usable("write");
  if (m.state != Impl::State::open) throw std::logic_error("RunStoreWriter: write before open");
  if (m.last_t_ns && f.t_ns <= *m.last_t_ns)
    throw std::invalid_argument("RunStoreWriter: time " + std::to_string(f.t_ns) + " ns does not increase (previous " +
                                std::to_string(*m.last_t_ns) + " ns)");
  const long long max_count = m.options.adc_bits ? (1LL << *m.options.adc_bits) - 1 : 0;
  for (std::size_t c = 0; c < m.channels; ++c) {
    const double v = f.value[c];
    if (!std::isfinite(v)) throw std::invalid_argument("RunStoreWriter: " + m.channel_names[c] + " is not finite");
    if (m.counts_channel[c] && (v != std::floor(v) || (m.options.adc_bits && (v < 0 || v > static_cast<double>(max_count)))))
      throw std::invalid_argument("RunStoreWriter: " + m.channel_names[c] + " = " + std::to_string(v) +
                                  " is not a valid count");
  }
  try {
    m.begin();
    if (!m.txn_first_t_ns) m.txn_first_t_ns = f.t_ns;
    auto& s = *m.insert_sample;
    sqlite3_stmt* st = s.get();
    s.bind(1, f.t_ns);
    s.bind(2, static_cast<std::int64_t>(f.seq));
    s.bind(3, static_cast<std::int64_t>(f.saturated));
    for (std::size_t c = 0; c < m.channels; ++c) {
      const double v = f.value[c];
      const int i = static_cast<int>(c) + 4;
      if (bind_as_integer(v)) s.bind(i, static_cast<std::int64_t>(v));
      else if (negative_zero(v)) s.bind_bytes(i, v);
      else s.bind(i, v);
    }
    s.step();
    sqlite3_reset(st);
  } catch (const DbError& e) {
    m.fail("writing a sample", e);
  }
  if (!m.first_t_ns) m.first_t_ns = f.t_ns;
  m.last_t_ns = f.t_ns;
  ++m.pending;
  if (m.pending >= m.options.max_in_flight_frames || f.t_ns - *m.txn_first_t_ns >= m.options.max_in_flight_ns) m.commit();
}

void RunStoreWriter::close() {
  auto& m = *impl_;
  if (m.state == Impl::State::done) return;
  m.check_usable("close");
  if (m.state != Impl::State::open) throw std::logic_error("RunStoreWriter: close before open");
  if (m.committed + m.pending == 0) {
    m.commit();  // the events and metadata stay; the run stays incomplete
    throw std::invalid_argument("RunStoreWriter: no samples written to " + m.path.string());
  }
  m.finish(true);
}

void RunStoreWriter::abort() {
  auto& m = *impl_;
  if (m.state == Impl::State::open) m.finish(false);
  if (m.state == Impl::State::created) m.state = Impl::State::done;
  if (m.state == Impl::State::failed) m.db.reset();
}

std::size_t RunStoreWriter::frames() const { return static_cast<std::size_t>(impl_->committed + impl_->pending); }
std::filesystem::path RunStoreWriter::path() const { return impl_->path; }

void RunStoreWriter::set_meta(const std::string& key, const std::string& value) {
  auto& m = *impl_;
  m.check_usable("set_meta");
  if (key.empty()) throw std::invalid_argument("RunStoreWriter: empty metadata key");
  if (m.state == Impl::State::created) {
    m.meta_before_open.emplace_back(key, value);
    return;
  }
  try {
    m.begin();
    m.meta(key, value);
  } catch (const DbError& e) {
    m.fail("writing metadata", e);
  }
}

void RunStoreWriter::add_event(const RunEvent& event) {
  auto& m = *impl_;
  m.check_usable("add_event");
  if (event.kind.empty()) throw std::invalid_argument("RunStoreWriter: event without a kind");
  if (m.state == Impl::State::created) {
    m.events_before_open.push_back(event);
    return;
  }
  try {
    m.begin();
    m.event(event);
  } catch (const DbError& e) {
    m.fail("writing an event", e);
  }
}

void RunStoreWriter::set_timing(const std::string& timing_json) {
  auto& m = *impl_;
  m.check_usable("set_timing");
  if (m.state == Impl::State::created) {
    m.timing_before_open = timing_json;
    return;
  }
  try {
    m.begin();
    m.timing(timing_json);
  } catch (const DbError& e) {
    m.fail("writing the timing statistics", e);
  }
}

std::uint64_t RunStoreWriter::flush() {
  auto& m = *impl_;
  if (m.state == Impl::State::failed) m.throw_failure();
  if (m.state != Impl::State::open) return m.committed;
  return m.commit();
}

std::uint64_t RunStoreWriter::committed() const { return impl_->committed; }

}  // namespace memsnav::io
