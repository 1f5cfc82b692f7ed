#pragma once
// `record --publish` and `run --publish`: the unit's telemetry publisher attached to the job's hooks
// (private to the app layer; docs/telemetry.md).
#include <cstddef>
#include <memory>
#include <string>

#include "memsnav/app/record.hpp"
#include "memsnav/app/run_session.hpp"
#include "memsnav/io/mqtt.hpp"
#include "memsnav/io/run_store.hpp"

namespace memsnav::app::detail {

/// Event kind under which `record --publish` keeps every telemetry message in its run store: detail
/// {"channel": "state"|"event", "payload": {the message}, "seq": N}.
inline constexpr const char* kTelemetryRunEvent = "telemetry";
/// Acknowledged messages a unit keeps in memory for resend requests (docs/telemetry.md, "Resend"),
/// messages: without a run store (run --publish) about 5 MB; with one (record --publish) only the part
/// not yet committed to it needs memory.
inline constexpr std::size_t kHistoryMessages = 10'000;
inline constexpr std::size_t kHistoryMessagesWithRunStore = 1'000;

/// Checks the request (RequestError naming "publish.broker_url", "publish.unit", "publish.incident",
/// "publish.password_file", "publish.ca_file", "publish.rate_hz") and starts the publisher; the broker
/// need not be reachable yet (it is retried in the background). run_store: the run being written
/// (record): every telemetry message is added to it as a kTelemetryRunEvent event (on the thread that
/// feeds the publisher, the writer's) and read back from the file to answer resend requests; nullptr
/// (run): the in-memory history only.
std::unique_ptr<io::UnitPublisher> open_publisher(const PublishRequest& request, const std::string& method,
                                                  io::RunStoreWriter* run_store = nullptr);

/// Chains the publisher after the hooks already set: states (position, heading, still while the run
/// flow calibrates) and the events start / stop / recalibrate; the run's own events ("state",
/// "position") are not telemetry events and stay local. navigating false (a recording without a
/// navigator): no state messages at all, only events and status; a state would put the unit at the
/// entry point for the whole incident.
void attach_publisher(RecordHooks& hooks, io::UnitPublisher& publisher, bool navigating = true);

/// The same for `run`: its states (hooks.state, the RecordState of record) go out through the mapping
/// above; the flow's Start, Recalibrate and end of gathering (Stop, target reached, end of source)
/// become the telemetry events start / recalibrate / stop. Chained after the hooks already set.
void attach_publisher(RunSessionHooks& hooks, io::UnitPublisher& publisher);

/// Publishes the final offline status, waits up to request.linger_s for acknowledgements, disconnects,
/// and returns the counters.
RecordResult::Published finish_publisher(io::UnitPublisher& publisher, const PublishRequest& request);

}  // namespace memsnav::app::detail
