#pragma once
// `record --publish` and `run --publish`: the unit's telemetry publisher attached to the job's hooks
// (private to the app layer; docs/telemetry.md).
#include <memory>
#include <string>

#include "memsnav/app/record.hpp"
#include "memsnav/app/run_session.hpp"
#include "memsnav/io/mqtt.hpp"

namespace memsnav::app::detail {

/// Checks the request (RequestError naming "publish.broker_url", "publish.unit", "publish.incident",
/// "publish.password_file", "publish.ca_file", "publish.rate_hz") and starts the publisher; the broker
/// need not be reachable yet (it is retried in the background).
std::unique_ptr<io::UnitPublisher> open_publisher(const PublishRequest& request, const std::string& method);

/// Chains the publisher after the hooks already set: states (position, heading, still while the run
/// flow calibrates) and the events start / stop / recalibrate; the run's own events ("state",
/// "position") are not telemetry events and stay local.
void attach_publisher(RecordHooks& hooks, io::UnitPublisher& publisher);

/// The same for `run`: its states (hooks.state, the RecordState of record) go out through the mapping
/// above; the flow's Start, Recalibrate and end of gathering (Stop, target reached, end of source)
/// become the telemetry events start / recalibrate / stop. Chained after the hooks already set.
void attach_publisher(RunSessionHooks& hooks, io::UnitPublisher& publisher);

/// Publishes the final offline status, waits up to request.linger_s for acknowledgements, disconnects,
/// and returns the counters.
RecordResult::Published finish_publisher(io::UnitPublisher& publisher, const PublishRequest& request);

}  // namespace memsnav::app::detail
