#pragma once
// The telemetry options that `record` and `run` share (--publish URL --unit NAME --incident ID, the broker
// login and rate; docs/telemetry.md), how their request fields are spelt on the command line, and the
// summary line printed at the end (publish_cli.cpp).
#include <CLI/CLI.hpp>

#include <memory>
#include <optional>
#include <string>

#include "memsnav/app/record.hpp"
#include "request_errors.hpp"

namespace memsnav::cli {

/// What the options fill in; read it in the subcommand's callback (after parsing).
class PublishOptions {
 public:
  /// Adds --publish, --unit, --incident, --mqtt-user, --mqtt-password-file, --mqtt-ca, --publish-rate.
  explicit PublishOptions(CLI::App* cmd);
  /// The request when --publish was given, nullopt otherwise.
  std::optional<app::PublishRequest> request() const;
  /// Request field -> option for the publish.* fields (merge into the job's OptionNames).
  static void add_names(OptionNames& names);

 private:
  std::shared_ptr<app::PublishRequest> req_ = std::make_shared<app::PublishRequest>();
  std::shared_ptr<std::string> password_file_ = std::make_shared<std::string>();
  std::shared_ptr<std::string> ca_file_ = std::make_shared<std::string>();
};

/// "Published N telemetry messages: ..." (stdout).
void print_published(const app::RecordResult::Published& p);

}  // namespace memsnav::cli
