#pragma once
// The incident store: one incident = one SQLite database (WAL) on the command post, written by
// `memsnav serve`. Every state and event a unit published, keyed on (unit, seq) so that a message that
// arrives twice (QoS 1, backfill after an outage, a bridged second path) is stored once; the units'
// online status, the alarms the server raised and cleared, and the counters of refused messages.
// Crash-safe: a kill at any moment loses at most the open transaction (the server commits every
// 100 ms), and the database always reopens (SQLite rolls the WAL forward).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "memsnav/io/telemetry.hpp"

namespace memsnav::io {

inline constexpr int kIncidentStoreSchemaVersion = 1;

struct StoredState {
  telemetry::StateMessage state;
  std::int64_t recv_ns = 0;   ///< server wall clock at arrival, ns since 1970 UTC
  bool backfilled = false;    ///< arrived well after it was produced (docs/telemetry.md)
};

struct StoredEvent {
  telemetry::EventMessage event;
  std::int64_t recv_ns = 0;
};

struct AlarmRecord {
  std::int64_t id = 0;
  std::string unit, kind;               ///< kind: motionless | lost_contact | divergence | a unit alarm name
  std::int64_t raised_ns = 0;           ///< server wall clock, ns since 1970 UTC
  std::optional<std::int64_t> cleared_ns;
  std::string detail;                   ///< human-readable reason
};

/// Seqs of a unit the server gave up on (docs/telemetry.md, "Resend"): the unit said it no longer has
/// them ("gone"), or it never answered the resend requests ("no_answer").
struct GapRecord {
  std::string unit;
  telemetry::SeqRange range;
  std::string reason;                   ///< "gone" | "no_answer"
  std::int64_t recorded_ns = 0;         ///< server wall clock, ns since 1970 UTC
};

struct UnitRecord {
  std::string name;
  bool online = false;
  std::string status_reason;            ///< reason of the last status ("connect", "will", "stop")
  std::int64_t first_recv_ns = 0, last_recv_ns = 0;  ///< first and last message from the unit, ns
  std::uint64_t samples = 0, events = 0;
  std::uint64_t last_seq = 0;           ///< highest seq stored
  std::optional<StoredState> latest;    ///< the state with the highest seq
};

class IncidentStore {
 public:
  /// Opens or creates the store for `incident`. InputError (file, 0, "incident") when the database
  /// belongs to another incident; InputError when it is not an incident store or newer than this build.
  IncidentStore(std::filesystem::path path, std::string incident);
  ~IncidentStore();  ///< commits an open transaction
  IncidentStore(const IncidentStore&) = delete;
  IncidentStore& operator=(const IncidentStore&) = delete;

  /// Groups the writes until commit() into one transaction (the server's 100 ms batches).
  void begin();
  void commit();

  /// Stores a state; false when (unit, seq) is already stored (nothing changes). recv_ns: ns since 1970.
  bool add_state(const telemetry::StateMessage& m, std::int64_t recv_ns, bool backfilled);
  /// Stores an event; false for a duplicate (unit, seq).
  bool add_event(const telemetry::EventMessage& m, std::int64_t recv_ns);
  /// Records a unit's status (creates the unit when new).
  void set_status(const telemetry::StatusMessage& m, std::int64_t recv_ns);
  /// Notes contact with a unit (any accepted message) at recv_ns.
  void touch_unit(const std::string& unit, std::int64_t recv_ns);
  /// Opens an alarm; returns its id.
  std::int64_t raise_alarm(const std::string& unit, const std::string& kind, std::int64_t raised_ns,
                           const std::string& detail);
  void clear_alarm(std::int64_t id, std::int64_t cleared_ns);
  /// Adds one to the counter of (reason, unit) (unit "" when the topic named none).
  void count_rejection(telemetry::Reject reason, const std::string& unit);
  /// Records seqs given up (a range already recorded from the same first seq is kept as it was).
  void record_gap(const GapRecord& gap);

  std::vector<UnitRecord> units() const;
  /// States of a unit with seq > after_seq, in seq order, at most limit.
  std::vector<StoredState> track(const std::string& unit, std::uint64_t after_seq = 0,
                                 std::size_t limit = 1'000'000) const;
  /// Events (every unit when unit is ""), in arrival order, the last `limit`.
  std::vector<StoredEvent> events(const std::string& unit = "", std::size_t limit = 1000) const;
  /// Alarms, newest first (active_only: not cleared).
  std::vector<AlarmRecord> alarms(bool active_only) const;
  /// Total refused messages per reason name (only reasons with a count).
  std::vector<std::pair<std::string, std::uint64_t>> rejections() const;
  std::uint64_t total_states() const;
  /// The seqs stored for a unit (states and events) as maximal runs of consecutive seqs, ascending.
  std::vector<telemetry::SeqRange> seq_ranges(const std::string& unit) const;
  /// Gaps given up (every unit when unit is ""), by unit and first seq.
  std::vector<GapRecord> gaps(const std::string& unit = "") const;
  const std::string& incident() const;
  const std::filesystem::path& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace memsnav::io
