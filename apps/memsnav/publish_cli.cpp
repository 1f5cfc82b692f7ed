#include "publish_cli.hpp"

#include <fmt/core.h>

#include "option_parse.hpp"

namespace memsnav::cli {

PublishOptions::PublishOptions(CLI::App* cmd) {
  auto* publish = cmd->add_option("--publish", req_->broker_url,
                                  "Publish telemetry to an incident broker, mqtt://HOST:PORT or mqtts://HOST:PORT (QoS 1,\n"
                                  "last will; docs/telemetry.md); needs --unit and --incident");
  cmd->add_option("--unit", req_->unit, "Unit name in the telemetry topics (and the broker login by default)")->needs(publish);
  cmd->add_option("--incident", req_->incident, "Incident id in the telemetry topics")->needs(publish);
  cmd->add_option("--mqtt-user", req_->username, "Broker login; default the unit name")->needs(publish);
  cmd->add_option("--mqtt-password-file", *password_file_, "File whose first line is the broker password")->needs(publish);
  cmd->add_option("--mqtt-ca", *ca_file_, "CA certificate (PEM) that signed an mqtts:// broker's certificate")->needs(publish);
  cmd->add_option("--publish-rate", req_->rate_hz, "State messages per second of data time, Hz; default 2 (0 = every state)")
      ->check(at_least(0.0, "Hz"))
      ->needs(publish);
  publish->needs("--unit")->needs("--incident");
}

std::optional<app::PublishRequest> PublishOptions::request() const {
  if (req_->broker_url.empty()) return std::nullopt;
  app::PublishRequest r = *req_;
  if (!password_file_->empty()) r.password_file = *password_file_;
  if (!ca_file_->empty()) r.ca_file = *ca_file_;
  return r;
}

void PublishOptions::add_names(OptionNames& names) {
  names.insert({{"publish.broker_url", "--publish"}, {"publish.unit", "--unit"}, {"publish.incident", "--incident"},
                {"publish.username", "--mqtt-user"}, {"publish.password_file", "--mqtt-password-file"},
                {"publish.ca_file", "--mqtt-ca"}, {"publish.rate_hz", "--publish-rate"}});
}

void print_published(const app::RecordResult::Published& p) {
  fmt::print("Published {} telemetry messages: {} acknowledged by the broker, {} not acknowledged, {} re-sent, "
             "{} reconnects\n",
             p.produced, p.acknowledged, p.pending, p.resent, p.reconnects);
}

}  // namespace memsnav::cli
