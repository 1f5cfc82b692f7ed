// `memsnav run --publish`: the test-bed flow publishes its states and its start / stop events through
// the same publisher as `record --publish` (src/app/record_publish.cpp) to a real mosquitto, and
// app::serve (in-process, the command post) stores them: every state the run says it produced is in the
// unit's track, in seq order, and the last one is the run's final position.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "http_client.hpp"
#include "memsnav/io/users.hpp"
#include "mosquitto_broker.hpp"
#include "scratch.hpp"
#include "serve_runner.hpp"
#include "wait_for.hpp"

namespace io = memsnav::io;
using memsnav::test::get_json;
using memsnav::test::http_request;
using memsnav::test::run_memsnav;
using memsnav::test::wait_for;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

using memsnav::test::kIncidentLogins;

}  // namespace

TEST(RunPublish, StatesAndEventsReachTheCommandPost) {
  memsnav::test::ScratchDir dir{"run-publish"};
  memsnav::test::MosquittoBroker broker{dir.path(), kIncidentLogins};
  const auto req = memsnav::test::local_serve_request(dir.path(), broker.url(), kIncidentLogins.at("command-post"));
  memsnav::test::ServeRunner srv(req);
  const int port = srv.port();
  const std::string cookie = memsnav::test::login_cookie(port);
  ASSERT_FALSE(cookie.empty());
  ASSERT_TRUE(wait_for([&] { return get_json(port, "/api/stats", cookie).value("broker_subscribed", false); }, 10s));
  std::ofstream(dir / "e1.pw") << "e1-pw\n";

  const auto r = run_memsnav("run --source sim:square --points 10 --samples 200 --mode standalone --out '" +
                             (dir / "run").string() + "' --publish " + broker.url() +
                             " --unit E1 --incident fire7 --publish-rate 0 --mqtt-password-file '" +
                             (dir / "e1.pw").string() + "'");
  ASSERT_EQ(r.rc, 0) << r.out << broker.log();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(Published (\d+) telemetry messages: (\d+) acknowledged)")))
      << r.out;
  const std::uint64_t produced = std::stoull(m[1]), acked = std::stoull(m[2]);
  EXPECT_EQ(acked, produced) << r.out;
  // --publish-rate 0: every frame after Start is a state (10 + 10 calibration frames, 200 gathered),
  // plus the start and stop events.
  EXPECT_EQ(produced, 10U + 10U + 200U + 2U) << r.out;
  std::smatch fp;
  ASSERT_TRUE(std::regex_search(r.out, fp, std::regex(R"(Final position: X = (-?[0-9.]+) m, Y = (-?[0-9.]+) m)")))
      << r.out;

  json track;
  ASSERT_TRUE(wait_for([&] {
    track = get_json(port, "/api/units/E1/track", cookie);
    return track.is_object() && track["rows"].size() == produced - 2;
  }, 10s)) << track.dump().substr(0, 300);
  const auto& rows = track["rows"];
  std::uint64_t last_seq = 0;
  for (const auto& row : rows) {
    EXPECT_GT(row[0].get<std::uint64_t>(), last_seq);
    last_seq = row[0].get<std::uint64_t>();
  }
  EXPECT_EQ(rows.front()[9].get<int>(), 1) << "calibrating: the unit is known to be still";
  EXPECT_EQ(rows.back()[9].get<int>(), 0);
  EXPECT_NEAR(rows.back()[3].get<double>(), std::stod(fp[1]), 5e-5) << "the last state is the final position";
  EXPECT_NEAR(rows.back()[4].get<double>(), std::stod(fp[2]), 5e-5);

  json alarms;
  std::vector<std::string> kinds;
  EXPECT_TRUE(wait_for([&] {  // the stop event may come a store transaction after the last state
    alarms = get_json(port, "/api/alarms", cookie);
    kinds.clear();
    for (const auto& e : alarms["events"])
      if (e["unit"] == "E1") kinds.push_back(e["kind"].get<std::string>());
    return kinds.size() == 2;
  }, 5s));
  ASSERT_EQ(kinds.size(), 2U) << alarms.dump();
  EXPECT_EQ(kinds.front(), "start");
  EXPECT_EQ(kinds.back(), "stop");
  json units;
  EXPECT_TRUE(wait_for([&] {  // the status may come a store transaction after the last state
    units = get_json(port, "/api/units", cookie);
    return units.is_object() && units["units"].size() == 1 && !units["units"][0]["online"].get<bool>();
  }, 5s)) << units.dump().substr(0, 300);
  ASSERT_EQ(units["units"].size(), 1U);
  EXPECT_EQ(units["units"][0]["status_reason"], "stop") << "the run's own offline status, not the will";
}
