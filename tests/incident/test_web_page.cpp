// The web page in Debian's headless Chromium through chromedriver (WebDriver over loopback HTTP): log in,
// check from the DOM that every unit and an injected man-down alarm are shown, keep a screenshot
// (artifacts/incident_page.png in the test's working directory). Suite name ends in "Long" (CTest label
// long): starting Chromium takes 5-20 s on the loaded 2-core machine.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <future>
#include <thread>

#include "http_client.hpp"
#include "memsnav/app/serve.hpp"
#include "memsnav/io/mqtt.hpp"
#include "memsnav/io/telemetry.hpp"
#include "memsnav/io/users.hpp"
#include "mosquitto_broker.hpp"
#include "scratch.hpp"
#include "serve_runner.hpp"

namespace io = memsnav::io;
namespace app = memsnav::app;
namespace tel = memsnav::io::telemetry;
using memsnav::test::http_request;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

using memsnav::test::kIncidentLogins;

std::string base64_decode(const std::string& in) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  int bits = 0, acc = 0;
  for (const char c : in) {
    const int v = val(c);
    if (v < 0) continue;
    acc = (acc << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((acc >> bits) & 0xff);
    }
  }
  return out;
}

class ChromeDriver {
 public:
  explicit ChromeDriver(const std::filesystem::path& profile) : port_(memsnav::test::free_loopback_port()) {
    pid_ = ::fork();
    if (pid_ == 0) {
      const std::string p = "--port=" + std::to_string(port_);
      ::execlp("chromedriver", "chromedriver", p.c_str(), "--silent", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (!memsnav::test::port_open(port_) && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(20ms);
    const json caps = {{"capabilities",
                        {{"alwaysMatch",
                          {{"browserName", "chrome"},
                           {"goog:chromeOptions",
                            {{"binary", "/usr/bin/chromium"},
                             {"args", {"--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                                       "--window-size=1280,800", "--user-data-dir=" + profile.string()}}}}}}}}};
    const auto r = call("POST", "/session", caps, 30000);
    session_ = r["value"].value("sessionId", "");
  }
  ~ChromeDriver() {
    if (!session_.empty()) call("DELETE", "/session/" + session_, json(), 10000);
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool ok() const { return !session_.empty(); }
  json call(const std::string& method, const std::string& path, const json& body = json::object(), int timeout_ms = 10000) {
    const auto r = http_request(port_, method, path, "", body.is_null() ? "" : body.dump(), 64 << 20, timeout_ms);
    const json j = json::parse(r.body, nullptr, false);
    return j.is_discarded() ? json::object() : j;
  }
  json s(const std::string& method, const std::string& path, const json& body = json::object()) {
    return call(method, "/session/" + session_ + path, body);
  }
  std::string element(const std::string& css) {
    const auto r = s("POST", "/element", {{"using", "css selector"}, {"value", css}});
    if (!r.contains("value") || !r["value"].is_object() || r["value"].empty()) return "";
    return r["value"].begin()->get<std::string>();
  }
  json script(const std::string& js) { return s("POST", "/execute/sync", {{"script", js}, {"args", json::array()}})["value"]; }

 private:
  int port_;
  pid_t pid_ = -1;
  std::string session_;
};

}  // namespace

TEST(WebPageLong, ShowsEveryUnitAndManDownInChromium) {
  memsnav::test::ScratchDir dir("web");
  memsnav::test::MosquittoBroker broker(dir.path(), kIncidentLogins);
  auto req = memsnav::test::local_serve_request(dir.path(), broker.url(), kIncidentLogins.at("command-post"));
  req.limits.silence_s = 120;  // the units below publish once and go quiet; only man_down is expected
  std::atomic<bool> stop{false};
  req.should_stop = [&] { return stop.load(); };
  std::promise<int> ready;
  req.on_ready = [&](int port) { ready.set_value(port); };
  // The units publish right away: wait for the server's subscription (a first start has no broker
  // session that would queue what comes before it).
  std::promise<void> subscribed;
  std::atomic<bool> once{false};
  req.on_subscribed = [&] {
    if (!once.exchange(true)) subscribed.set_value();
  };
  std::thread server([&] { app::serve(req); });
  const int port = ready.get_future().get();
  EXPECT_EQ(subscribed.get_future().wait_for(10s), std::future_status::ready) << "no SUBACK from the broker";

  for (const std::string name : {"E1", "E2", "E3"}) {
    io::MqttOptions o;
    o.password = kIncidentLogins.at(name);
    io::UnitPublisher p(io::parse_broker_url(broker.url()), o, {"fire7", name, "planar", 0.0, 1000, 10.0, {}, 0, {}, {}});
    const double dir_deg = name == "E1" ? 0 : name == "E2" ? 60 : 120;
    for (int i = 0; i < 40; ++i) {
      io::UnitTelemetryState s;
      s.t_ns = i * 100'000'000LL;
      s.p_nb_n[0] = 0.1 * i * std::cos(dir_deg * M_PI / 180);
      s.p_nb_n[1] = 0.1 * i * std::sin(dir_deg * M_PI / 180);
      s.heading_deg = dir_deg;
      s.cov_xy_m2[0] = s.cov_xy_m2[2] = 0.02 * (1 + i * 0.1);
      p.on_state(s);
    }
    if (name == "E2") p.on_event(4'000'000'000LL, "alarm", {{"alarm", "man_down"}, {"active", true}});
    p.flush(5s);
  }
  {
    // E3's seq 50 arrives after its publisher has gone (seqs 1..40 sent): 41..49 are missing, and E3's
    // card says so (", asked for again" follows while the server still counts E3 online).
    io::MqttOptions o;
    o.username = "E3";
    o.password = kIncidentLogins.at("E3");
    std::atomic<bool> connected{false};
    io::MqttClient::Callbacks cb;
    cb.on_connect = [&] { connected = true; };
    io::MqttClient late(io::parse_broker_url(broker.url()), o, cb);
    late.start();
    for (int i = 0; i < 100 && !connected; ++i) std::this_thread::sleep_for(50ms);
    ASSERT_TRUE(connected.load());
    tel::StateMessage m;
    m.unit = "E3";
    m.seq = 50;
    m.t_ns = 5'000'000'000LL;
    ASSERT_TRUE(late.publish(tel::topic("fire7", "E3", tel::Channel::state), tel::encode(m), 1, false));
    std::this_thread::sleep_for(300ms);
    late.stop();
  }

  {
    ChromeDriver wd(dir / "chrome-profile");
    ASSERT_TRUE(wd.ok()) << "chromedriver/chromium did not start (Debian packages chromium, chromium-driver)";
    wd.s("POST", "/url", {{"url", "http://127.0.0.1:" + std::to_string(port) + "/"}});
    const std::string user = wd.element("#user"), pass = wd.element("#password"), button = wd.element("#login-button");
    ASSERT_FALSE(user.empty() || pass.empty() || button.empty());
    wd.s("POST", "/element/" + user + "/value", {{"text", "chief"}});
    wd.s("POST", "/element/" + pass + "/value", {{"text", "hose-42"}});
    wd.s("POST", "/element/" + button + "/click");
    const std::string probe =
        "return [...document.querySelectorAll('#units .unit')].map(e => e.dataset.unit).join(',') + '|' +"
        "[...document.querySelectorAll('#units .alarm')].map(e => e.parentNode.dataset.unit + ':' + e.dataset.alarm).join(',') + '|' +"
        "document.querySelectorAll('#plan .marker').length + '|' + document.querySelectorAll('#alarms .banner').length + '|' +"
        "[...document.querySelectorAll('#units .missing')].map(e => e.parentNode.dataset.unit + ':' + e.textContent.split(',')[0]).join(',');";
    const std::string kExpected = "E1,E2,E3|E2:man_down|3|1|E3:9 samples missing";
    std::string dom;
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (std::chrono::steady_clock::now() < deadline) {
      const json v = wd.script(probe);
      dom = v.is_string() ? v.get<std::string>() : v.dump();
      if (dom == kExpected) break;
      std::this_thread::sleep_for(200ms);
    }
    EXPECT_EQ(dom, kExpected);
    const json shot = wd.s("GET", "/screenshot");
    ASSERT_TRUE(shot.contains("value") && shot["value"].is_string());
    const std::string png = base64_decode(shot["value"].get<std::string>());
    EXPECT_EQ(png.substr(1, 3), "PNG");
    std::filesystem::create_directories("artifacts");
    std::ofstream("artifacts/incident_page.png", std::ios::binary) << png;
  }
  stop = true;
  server.join();
}
