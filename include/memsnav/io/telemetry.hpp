#pragma once
// Telemetry payloads between body-worn units and the incident-command server (docs/telemetry.md).
// Topic layout: memsnav/v1/<incident>/<unit>/{state,event,status,resend,gone}. Payloads are JSON objects with
// "schema": 1. Encoding and decoding are pure (no broker, no clock): a unit encodes what its navigator
// produced, the server decodes what arrives and rejects anything malformed with a typed reason that it
// counts (it never throws on bad input and never stores a partly valid message).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace memsnav::io::telemetry {

/// Payload schema this build writes and the only one it accepts (a breaking change bumps it and the
/// topic's v1 together; new optional keys do not).
inline constexpr int kSchemaVersion = 1;
/// Topic prefix of schema 1.
inline constexpr std::string_view kTopicRoot = "memsnav/v1";
/// Largest payload accepted, bytes (a state message is about 450 bytes).
inline constexpr std::size_t kMaxPayloadBytes = 4096;
/// Longest incident or unit name, characters ([A-Za-z0-9_.-], not starting with '.').
inline constexpr std::size_t kMaxNameLength = 64;

/// state, event, status: unit -> server. resend: server -> unit (send these seqs again); gone: unit ->
/// server (the seqs asked for that the unit no longer has). docs/telemetry.md, "Resend".
enum class Channel { state, event, status, resend, gone };
std::string_view channel_name(Channel c);

/// Why a message was refused. Every value is counted by the server under reject_name().
enum class Reject {
  none,
  bad_topic,       ///< not memsnav/v1/<incident>/<unit>/<channel>, or another incident
  oversize,        ///< payload above kMaxPayloadBytes
  malformed,       ///< not a JSON object
  wrong_schema,    ///< "schema" missing or not kSchemaVersion
  missing_field,   ///< a required key is absent
  bad_type,        ///< a key holds the wrong JSON type
  not_finite,      ///< a number is NaN/inf or outside the representable range
  bad_value,       ///< a value out of its domain (negative sigma, unknown status, bad name, ...)
  unit_mismatch,   ///< payload "unit" differs from the topic's unit
  duplicate,       ///< (server) unit+seq already stored: counted, not an error of the payload
};
inline constexpr int kRejectCount = 11;
std::string_view reject_name(Reject r);

/// True for a valid incident/unit name (1..kMaxNameLength of [A-Za-z0-9_.-], first not '.'): no MQTT
/// wildcard, no '/', so a name is one topic level.
bool valid_name(std::string_view name);

struct Topic {
  std::string incident;
  std::string unit;
  Channel channel = Channel::state;
};
/// "memsnav/v1/<incident>/<unit>/<channel>". std::invalid_argument for an invalid name.
std::string topic(const std::string& incident, const std::string& unit, Channel channel);
/// The server's subscription for one incident: "memsnav/v1/<incident>/+/+".
std::string incident_filter(const std::string& incident);
/// Parses a topic; nullopt when it is not of the layout above.
std::optional<Topic> parse_topic(std::string_view topic);

/// 1-sigma horizontal position uncertainty: covariance of (x, y) in n, m^2, and its ellipse.
struct Ellipse {
  double a_m = 0.0;          ///< semi-major axis, m
  double b_m = 0.0;          ///< semi-minor axis, m
  double angle_deg = 0.0;    ///< direction of the major axis from n's x, deg, clockwise positive, [0, 180)
};
/// Ellipse of the 2x2 covariance [[xx, xy], [xy, yy]] (m^2). std::invalid_argument when not finite or
/// not positive semi-definite (a negative eigenvalue beyond rounding).
Ellipse ellipse_1sigma(double cov_xx_m2, double cov_xy_m2, double cov_yy_m2);

/// Navigation state of one unit (channel "state").
struct StateMessage {
  std::string unit;
  std::uint64_t seq = 0;            ///< per unit, strictly increasing over state and event messages
  std::int64_t t_ns = 0;            ///< data time of the state, ns (the unit's sample clock)
  std::int64_t wall_ns = 0;         ///< unit's wall clock when the state was produced, ns since 1970 UTC
  double p_nb_n[3] = {0, 0, 0};     ///< position in n, m (conventions.md: x initial forward, y right, z down)
  double v_nb_n[3] = {0, 0, 0};     ///< velocity in n, m/s
  double heading_deg = 0.0;         ///< heading, deg, clockwise positive from n's x
  double cov_xy_m2[3] = {0, 0, 0};  ///< horizontal position covariance xx, xy, yy, m^2 (0s: unknown)
  bool still = false;               ///< the navigator's still (stance/at rest) flag
  std::optional<double> battery_frac;  ///< battery charge, 0..1
  std::optional<double> link_dbm;      ///< radio link strength, dBm
  std::string navigator;               ///< method name ("planar-ekf"), may be empty
};

/// Something that happened at one unit (channel "event").
struct EventMessage {
  std::string unit;
  std::uint64_t seq = 0;            ///< same counter as the state messages
  std::int64_t t_ns = 0;            ///< data time, ns
  std::int64_t wall_ns = 0;         ///< ns since 1970 UTC
  std::string kind;                 ///< start | stop | recalibrate | alarm | still_start | still_end | note
  nlohmann::json detail = nlohmann::json::object();  ///< kind-specific fields (alarm: "alarm", "active")
};

/// Online/offline of a unit (channel "status", retained; the last will is the "offline" one).
struct StatusMessage {
  std::string unit;
  bool online = false;
  std::int64_t wall_ns = 0;         ///< ns since 1970 UTC; 0 in a last will (written at connect time)
  std::string reason;               ///< "connect", "stop", "will" (broker-published), ...
  /// The highest seq the unit has produced when it sent this (0: none yet); absent in a last will and
  /// from units older than the resend protocol. Lets the server see a gap at the end of the stream.
  std::optional<std::uint64_t> last_seq;
};

/// A closed range of seqs, 1 <= from <= to.
struct SeqRange {
  std::uint64_t from = 0, to = 0;
  std::uint64_t size() const { return to - from + 1; }
  bool operator==(const SeqRange&) const = default;
};
/// Most ranges in one resend or gone message, and most seqs a unit answers per resend request.
inline constexpr std::size_t kMaxResendRanges = 64;
inline constexpr std::uint64_t kMaxResendSeqs = 5000;

/// Server -> unit (channel "resend" of the unit, QoS 1, not retained): publish these seqs again as
/// normal state/event messages (same seq; the server drops what it already has).
struct ResendRequest {
  std::string unit;                 ///< the unit asked (the topic's unit)
  std::vector<SeqRange> ranges;     ///< 1..kMaxResendRanges ranges
  std::int64_t wall_ns = 0;         ///< server wall clock, ns since 1970 UTC
};

/// Unit -> server (channel "gone", QoS 1): seqs of a resend request that the unit cannot send (no
/// longer kept, or never produced). The server records them as known gaps and stops asking.
struct GoneMessage {
  std::string unit;
  std::vector<SeqRange> ranges;     ///< 1..kMaxResendRanges ranges
  std::int64_t wall_ns = 0;         ///< unit wall clock, ns since 1970 UTC
};

/// Encoders: a compact JSON object. std::invalid_argument for a value the decoder would refuse (NaN,
/// a bad name, an unknown event kind), so a unit never puts a message on the wire that is refused.
std::string encode(const StateMessage& m);
std::string encode(const EventMessage& m);
std::string encode(const StatusMessage& m);
std::string encode(const ResendRequest& m);
std::string encode(const GoneMessage& m);

/// A decoded message or the reason it was refused (detail names the key).
template <class T>
struct Decoded {
  std::optional<T> value;
  Reject reason = Reject::none;
  std::string detail;
  explicit operator bool() const { return value.has_value(); }
};

/// Decoders check size, JSON, schema, every required key and type, finiteness and domains, and that
/// the payload's "unit" equals topic_unit (the broker's ACL ties the topic to the unit's login).
Decoded<StateMessage> decode_state(std::string_view payload, std::string_view topic_unit);
Decoded<EventMessage> decode_event(std::string_view payload, std::string_view topic_unit);
Decoded<StatusMessage> decode_status(std::string_view payload, std::string_view topic_unit);
/// Ranges: an array of 1..kMaxResendRanges [from, to] pairs of seqs (1..2^53, from <= to).
Decoded<ResendRequest> decode_resend(std::string_view payload, std::string_view topic_unit);
Decoded<GoneMessage> decode_gone(std::string_view payload, std::string_view topic_unit);

/// A message that arrived on any channel of an incident, decoded by its topic.
struct Incoming {
  Topic topic;
  std::optional<StateMessage> state;
  std::optional<EventMessage> event;
  std::optional<StatusMessage> status;
  std::optional<ResendRequest> resend;
  std::optional<GoneMessage> gone;
  Reject reason = Reject::none;
  std::string detail;
  std::string unit_hint;  ///< the topic's unit when the topic parsed (for per-unit reject counters)
};
/// Topic check (layout and incident) then the channel's decoder.
Incoming decode(std::string_view topic, std::string_view payload, std::string_view incident);

/// An "alarm" event's alarm name and whether it is raised (detail "active", default true); nullopt for
/// other kinds or an alarm event without a valid "alarm" name.
struct UnitAlarm {
  std::string name;
  bool active = true;
};
std::optional<UnitAlarm> unit_alarm(const EventMessage& m);

/// The known event kinds (encode refuses others; decode accepts any valid name for forward
/// compatibility and the server shows it as is).
bool known_event_kind(std::string_view kind);

}  // namespace memsnav::io::telemetry
