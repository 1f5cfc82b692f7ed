// SQLite incident store (include/memsnav/io/incident_store.hpp).
// journal_mode=WAL with synchronous=NORMAL: a killed server loses nothing committed and the file always
// reopens; only a power cut of the command post can lose the last commits (never corrupt the file).
// FULL would fsync every 100 ms batch for a guarantee the broker cannot give either (it holds QoS 1
// messages in memory), so NORMAL is the better trade on a laptop's disk.
#include "memsnav/io/incident_store.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "memsnav/core/error.hpp"
#include "sqlite_db.hpp"

namespace memsnav::io {
namespace {

const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS units (
  name TEXT PRIMARY KEY, online INTEGER NOT NULL DEFAULT 0, status_reason TEXT NOT NULL DEFAULT '',
  first_recv_ns INTEGER NOT NULL, last_recv_ns INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS samples (
  unit TEXT NOT NULL, seq INTEGER NOT NULL, t_ns INTEGER NOT NULL, wall_ns INTEGER NOT NULL,
  recv_ns INTEGER NOT NULL, x REAL, y REAL, z REAL, vx REAL, vy REAL, vz REAL, heading_deg REAL,
  cxx REAL, cxy REAL, cyy REAL, still INTEGER, battery REAL, link_dbm REAL, navigator TEXT,
  backfilled INTEGER NOT NULL, PRIMARY KEY (unit, seq)) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS events (
  unit TEXT NOT NULL, seq INTEGER NOT NULL, t_ns INTEGER NOT NULL, wall_ns INTEGER NOT NULL,
  recv_ns INTEGER NOT NULL, kind TEXT NOT NULL, detail TEXT NOT NULL, PRIMARY KEY (unit, seq));
CREATE TABLE IF NOT EXISTS alarms (
  id INTEGER PRIMARY KEY, unit TEXT NOT NULL, kind TEXT NOT NULL, raised_ns INTEGER NOT NULL,
  cleared_ns INTEGER, detail TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS rejections (
  reason TEXT NOT NULL, unit TEXT NOT NULL, count INTEGER NOT NULL, PRIMARY KEY (reason, unit));
CREATE TABLE IF NOT EXISTS gaps (
  unit TEXT NOT NULL, from_seq INTEGER NOT NULL, to_seq INTEGER NOT NULL, reason TEXT NOT NULL,
  recorded_ns INTEGER NOT NULL, PRIMARY KEY (unit, from_seq));
)sql";

using sqlite::Db;
using sqlite::DbError;
using sqlite::Stmt;

const char* kSampleColumns =
    "unit, seq, t_ns, wall_ns, recv_ns, x, y, z, vx, vy, vz, heading_deg, cxx, cxy, cyy, still, battery, "
    "link_dbm, navigator, backfilled";

StoredState read_state(const Stmt& q) {
  StoredState s;
  auto& m = s.state;
  m.unit = q.text(0);
  m.seq = static_cast<std::uint64_t>(q.int64(1));
  m.t_ns = q.int64(2);
  m.wall_ns = q.int64(3);
  s.recv_ns = q.int64(4);
  for (int i = 0; i < 3; ++i) {
    m.p_nb_n[i] = q.real(5 + i);
    m.v_nb_n[i] = q.real(8 + i);
    m.cov_xy_m2[i] = q.real(12 + i);
  }
  m.heading_deg = q.real(11);
  m.still = q.int64(15) != 0;
  if (!q.is_null(16)) m.battery_frac = q.real(16);
  if (!q.is_null(17)) m.link_dbm = q.real(17);
  m.navigator = q.text(18);
  s.backfilled = q.int64(19) != 0;
  return s;
}

}  // namespace

struct IncidentStore::Impl {
  std::filesystem::path path;
  std::string incident;
  std::optional<Db> db;  // empty once opening failed
  mutable std::mutex mu;
  bool in_tx = false;
};

IncidentStore::IncidentStore(std::filesystem::path path, std::string incident) : impl_(std::make_unique<Impl>()) {
  impl_->path = std::move(path);
  impl_->incident = std::move(incident);
  const std::string file = impl_->path.string();
  try {
    impl_->db.emplace(impl_->path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX);
  } catch (const DbError& e) {
    throw InputError(file, 0, "", std::string("cannot open incident store: ") + e.what());
  }
  Db& db = *impl_->db;
  try {
    db.exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON;");
    db.exec("BEGIN IMMEDIATE");
    db.exec(kSchema);
    Stmt get(db, "SELECT value FROM meta WHERE key = ?");
    get.bind(1, std::string("schema_version"));
    if (get.step()) {
      const int v = std::stoi(get.text(0));
      if (v > kIncidentStoreSchemaVersion)
        throw InputError(file, 0, "schema_version", "incident store schema " + std::to_string(v) + " is newer than this build");
      get.reset();
      get.bind(1, std::string("incident"));
      if (get.step() && get.text(0) != impl_->incident)
        throw InputError(file, 0, "incident", "the store belongs to incident '" + get.text(0) + "', not '" +
                                                  impl_->incident + "'");
    } else {
      Stmt put(db, "INSERT INTO meta(key, value) VALUES (?, ?)");
      put.bind(1, std::string("schema_version")).bind(2, std::to_string(kIncidentStoreSchemaVersion)).step();
      put.reset();
      put.bind(1, std::string("incident")).bind(2, impl_->incident).step();
    }
    db.exec("COMMIT");
    // Later failures (a full disk while serving) name the store.
    db.set_context("incident store " + file + ": ");
  } catch (const std::exception& e) {  // also std::stoi's on a damaged schema_version
    impl_->db.reset();
    if (dynamic_cast<const InputError*>(&e)) throw;
    throw InputError(file, 0, "", std::string("not an incident store: ") + e.what());
  }
}

IncidentStore::~IncidentStore() {
  if (impl_->db && impl_->in_tx) sqlite3_exec(impl_->db->get(), "COMMIT", nullptr, nullptr, nullptr);
}

void IncidentStore::begin() {
  std::lock_guard<std::mutex> lock(impl_->mu);
  if (impl_->in_tx) return;
  impl_->db->exec("BEGIN IMMEDIATE");
  impl_->in_tx = true;
}

void IncidentStore::commit() {
  std::lock_guard<std::mutex> lock(impl_->mu);
  if (!impl_->in_tx) return;
  impl_->db->exec("COMMIT");
  impl_->in_tx = false;
}

namespace {
void touch(const Db& db, const std::string& unit, std::int64_t recv_ns) {
  Stmt q(db,
         "INSERT INTO units(name, first_recv_ns, last_recv_ns) VALUES (?1, ?2, ?2) "
         "ON CONFLICT(name) DO UPDATE SET last_recv_ns = max(last_recv_ns, ?2)");
  q.bind(1, unit).bind(2, recv_ns).step();
}
}  // namespace

void IncidentStore::touch_unit(const std::string& unit, std::int64_t recv_ns) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  touch(*impl_->db, unit, recv_ns);
}

bool IncidentStore::add_state(const telemetry::StateMessage& m, std::int64_t recv_ns, bool backfilled) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Stmt q(*impl_->db,
         "INSERT OR IGNORE INTO samples(unit, seq, t_ns, wall_ns, recv_ns, x, y, z, vx, vy, vz, heading_deg, "
         "cxx, cxy, cyy, still, battery, link_dbm, navigator, backfilled) "
         "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20)");
  q.bind(1, m.unit).bind(2, static_cast<std::int64_t>(m.seq)).bind(3, m.t_ns).bind(4, m.wall_ns).bind(5, recv_ns);
  for (int i = 0; i < 3; ++i) {
    q.bind(6 + i, m.p_nb_n[i]).bind(9 + i, m.v_nb_n[i]).bind(13 + i, m.cov_xy_m2[i]);
  }
  q.bind(12, m.heading_deg).bind(16, std::int64_t{m.still ? 1 : 0});
  if (m.battery_frac) q.bind(17, *m.battery_frac); else q.bind_null(17);
  if (m.link_dbm) q.bind(18, *m.link_dbm); else q.bind_null(18);
  q.bind(19, m.navigator).bind(20, std::int64_t{backfilled ? 1 : 0});
  q.step();
  const bool added = sqlite3_changes(impl_->db->get()) > 0;
  touch(*impl_->db, m.unit, recv_ns);
  return added;
}

bool IncidentStore::add_event(const telemetry::EventMessage& m, std::int64_t recv_ns) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Stmt q(*impl_->db,
         "INSERT OR IGNORE INTO events(unit, seq, t_ns, wall_ns, recv_ns, kind, detail) VALUES (?, ?, ?, ?, ?, ?, ?)");
  q.bind(1, m.unit).bind(2, static_cast<std::int64_t>(m.seq)).bind(3, m.t_ns).bind(4, m.wall_ns).bind(5, recv_ns);
  q.bind(6, m.kind).bind(7, m.detail.dump()).step();
  const bool added = sqlite3_changes(impl_->db->get()) > 0;
  touch(*impl_->db, m.unit, recv_ns);
  return added;
}

void IncidentStore::set_status(const telemetry::StatusMessage& m, std::int64_t recv_ns) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  touch(*impl_->db, m.unit, recv_ns);
  Stmt q(*impl_->db, "UPDATE units SET online = ?, status_reason = ? WHERE name = ?");
  q.bind(1, std::int64_t{m.online ? 1 : 0}).bind(2, m.reason).bind(3, m.unit).step();
}

std::int64_t IncidentStore::raise_alarm(const std::string& unit, const std::string& kind, std::int64_t raised_ns,
                                        const std::string& detail) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Stmt q(*impl_->db, "INSERT INTO alarms(unit, kind, raised_ns, detail) VALUES (?, ?, ?, ?)");
  q.bind(1, unit).bind(2, kind).bind(3, raised_ns).bind(4, detail).step();
  return sqlite3_last_insert_rowid(impl_->db->get());
}

void IncidentStore::clear_alarm(std::int64_t id, std::int64_t cleared_ns) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Stmt q(*impl_->db, "UPDATE alarms SET cleared_ns = ? WHERE id = ? AND cleared_ns IS NULL");
  q.bind(1, cleared_ns).bind(2, id).step();
}

void IncidentStore::count_rejection(telemetry::Reject reason, const std::string& unit) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Stmt q(*impl_->db,
         "INSERT INTO rejections(reason, unit, count) VALUES (?, ?, 1) "
         "ON CONFLICT(reason, unit) DO UPDATE SET count = count + 1");
  q.bind(1, std::string(telemetry::reject_name(reason))).bind(2, unit).step();
}

void IncidentStore::record_gap(const GapRecord& g) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Stmt q(*impl_->db, "INSERT OR IGNORE INTO gaps(unit, from_seq, to_seq, reason, recorded_ns) VALUES (?, ?, ?, ?, ?)");
  q.bind(1, g.unit).bind(2, static_cast<std::int64_t>(g.range.from)).bind(3, static_cast<std::int64_t>(g.range.to));
  q.bind(4, g.reason).bind(5, g.recorded_ns).step();
}

std::vector<telemetry::SeqRange> IncidentStore::seq_ranges(const std::string& unit) const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  // Gaps and islands: consecutive seqs share seq - row_number().
  Stmt q(*impl_->db,
         "SELECT min(seq), max(seq) FROM (SELECT seq, seq - row_number() OVER (ORDER BY seq) AS island FROM "
         "(SELECT seq FROM samples WHERE unit = ?1 UNION SELECT seq FROM events WHERE unit = ?1)) "
         "GROUP BY island ORDER BY 1");
  q.bind(1, unit);
  std::vector<telemetry::SeqRange> out;
  while (q.step()) out.push_back({static_cast<std::uint64_t>(q.int64(0)), static_cast<std::uint64_t>(q.int64(1))});
  return out;
}

std::vector<GapRecord> IncidentStore::gaps(const std::string& unit) const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Stmt q(*impl_->db,
         "SELECT unit, from_seq, to_seq, reason, recorded_ns FROM gaps WHERE (?1 = '' OR unit = ?1) ORDER BY unit, from_seq");
  q.bind(1, unit);
  std::vector<GapRecord> out;
  while (q.step())
    out.push_back({q.text(0), {static_cast<std::uint64_t>(q.int64(1)), static_cast<std::uint64_t>(q.int64(2))}, q.text(3),
                   q.int64(4)});
  return out;
}

std::vector<UnitRecord> IncidentStore::units() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  const Db& db = *impl_->db;
  std::vector<UnitRecord> out;
  Stmt q(db, "SELECT name, online, status_reason, first_recv_ns, last_recv_ns FROM units ORDER BY name");
  while (q.step()) {
    UnitRecord u;
    u.name = q.text(0);
    u.online = q.int64(1) != 0;
    u.status_reason = q.text(2);
    u.first_recv_ns = q.int64(3);
    u.last_recv_ns = q.int64(4);
    out.push_back(std::move(u));
  }
  Stmt cnt(db, "SELECT count(*), coalesce(max(seq), 0) FROM samples WHERE unit = ?");
  Stmt ev(db, "SELECT count(*), coalesce(max(seq), 0) FROM events WHERE unit = ?");
  Stmt last(db, std::string("SELECT ") + kSampleColumns + " FROM samples WHERE unit = ? ORDER BY seq DESC LIMIT 1");
  for (auto& u : out) {
    cnt.bind(1, u.name);
    cnt.step();
    u.samples = static_cast<std::uint64_t>(cnt.int64(0));
    u.last_seq = static_cast<std::uint64_t>(cnt.int64(1));
    cnt.reset();
    ev.bind(1, u.name);
    ev.step();
    u.events = static_cast<std::uint64_t>(ev.int64(0));
    u.last_seq = std::max(u.last_seq, static_cast<std::uint64_t>(ev.int64(1)));
    ev.reset();
    last.bind(1, u.name);
    if (last.step()) u.latest = read_state(last);
    last.reset();
  }
  return out;
}

std::vector<StoredState> IncidentStore::track(const std::string& unit, std::uint64_t after_seq, std::size_t limit) const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Stmt q(*impl_->db, std::string("SELECT ") + kSampleColumns + " FROM samples WHERE unit = ? AND seq > ? ORDER BY seq LIMIT ?");
  q.bind(1, unit).bind(2, static_cast<std::int64_t>(after_seq)).bind(3, static_cast<std::int64_t>(limit));
  std::vector<StoredState> out;
  while (q.step()) out.push_back(read_state(q));
  return out;
}

std::vector<StoredEvent> IncidentStore::events(const std::string& unit, std::size_t limit) const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Stmt q(*impl_->db,
         "SELECT unit, seq, t_ns, wall_ns, recv_ns, kind, detail FROM "
         "(SELECT * FROM events WHERE (?1 = '' OR unit = ?1) ORDER BY recv_ns DESC, seq DESC LIMIT ?2) "
         "ORDER BY recv_ns, seq");
  q.bind(1, unit).bind(2, static_cast<std::int64_t>(limit));
  std::vector<StoredEvent> out;
  while (q.step()) {
    StoredEvent e;
    e.event.unit = q.text(0);
    e.event.seq = static_cast<std::uint64_t>(q.int64(1));
    e.event.t_ns = q.int64(2);
    e.event.wall_ns = q.int64(3);
    e.recv_ns = q.int64(4);
    e.event.kind = q.text(5);
    e.event.detail = nlohmann::json::parse(q.text(6), nullptr, false);
    if (e.event.detail.is_discarded()) e.event.detail = nlohmann::json::object();
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<AlarmRecord> IncidentStore::alarms(bool active_only) const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Stmt q(*impl_->db, active_only
                        ? "SELECT id, unit, kind, raised_ns, cleared_ns, detail FROM alarms WHERE cleared_ns IS NULL ORDER BY id DESC"
                        : "SELECT id, unit, kind, raised_ns, cleared_ns, detail FROM alarms ORDER BY id DESC");
  std::vector<AlarmRecord> out;
  while (q.step()) {
    AlarmRecord a;
    a.id = q.int64(0);
    a.unit = q.text(1);
    a.kind = q.text(2);
    a.raised_ns = q.int64(3);
    if (!q.is_null(4)) a.cleared_ns = q.int64(4);
    a.detail = q.text(5);
    out.push_back(std::move(a));
  }
  return out;
}

std::vector<std::pair<std::string, std::uint64_t>> IncidentStore::rejections() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Stmt q(*impl_->db, "SELECT reason, sum(count) FROM rejections GROUP BY reason ORDER BY reason");
  std::vector<std::pair<std::string, std::uint64_t>> out;
  while (q.step()) out.emplace_back(q.text(0), static_cast<std::uint64_t>(q.int64(1)));
  return out;
}

std::uint64_t IncidentStore::total_states() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Stmt q(*impl_->db, "SELECT count(*) FROM samples");
  q.step();
  return static_cast<std::uint64_t>(q.int64(0));
}

const std::string& IncidentStore::incident() const { return impl_->incident; }
const std::filesystem::path& IncidentStore::path() const { return impl_->path; }

}  // namespace memsnav::io
