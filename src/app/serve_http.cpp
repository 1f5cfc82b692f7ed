// HTTP(S) front end of `memsnav serve` (routes in include/memsnav/app/serve.hpp), Debian's cpp-httplib.
#include <httplib.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "memsnav/app/request.hpp"
#include "serve_core.hpp"
#include "web_assets.hpp"

namespace memsnav::app::detail {
namespace {

using nlohmann::json;
constexpr const char* kCookie = "memsnav_session";

json state_obj(const io::StoredState& s) {
  const auto& m = s.state;
  const auto e = io::telemetry::ellipse_1sigma(m.cov_xy_m2[0], m.cov_xy_m2[1], m.cov_xy_m2[2]);
  json j = {{"unit", m.unit}, {"seq", m.seq}, {"t_ns", m.t_ns}, {"wall_ns", m.wall_ns}, {"recv_ns", s.recv_ns},
            {"p_nb_n", {m.p_nb_n[0], m.p_nb_n[1], m.p_nb_n[2]}}, {"v_nb_n", {m.v_nb_n[0], m.v_nb_n[1], m.v_nb_n[2]}},
            {"heading_deg", m.heading_deg}, {"ellipse", {{"a_m", e.a_m}, {"b_m", e.b_m}, {"angle_deg", e.angle_deg}}},
            {"still", m.still}, {"backfilled", s.backfilled}, {"navigator", m.navigator}};
  if (m.battery_frac) j["battery_frac"] = *m.battery_frac;
  if (m.link_dbm) j["link_dbm"] = *m.link_dbm;
  return j;
}

std::string cookie_token(const httplib::Request& req) {
  const std::string c = req.get_header_value("Cookie");
  const std::string key = std::string(kCookie) + "=";
  std::size_t pos = 0;
  while ((pos = c.find(key, pos)) != std::string::npos) {
    if (pos == 0 || c[pos - 1] == ' ' || c[pos - 1] == ';') {
      const auto start = pos + key.size();
      const auto end = c.find(';', start);
      return c.substr(start, end == std::string::npos ? std::string::npos : end - start);
    }
    pos += key.size();
  }
  return "";
}

void send_json(httplib::Response& res, const json& j, int status = 200) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(j.dump(), "application/json");
}

std::uint64_t param_u64(const httplib::Request& req, const char* name, std::uint64_t fallback) {
  if (!req.has_param(name)) return fallback;
  const std::string v = req.get_param_value(name);
  if (v.empty() || v.size() > 19 || v.find_first_not_of("0123456789") != std::string::npos) return fallback;
  return std::stoull(v);
}

}  // namespace

std::string state_json(const io::StoredState& s) { return state_obj(s).dump(); }

struct HttpFrontEnd::Impl {
  explicit Impl(ServeCore& c) : core(c) {}
  ServeCore& core;
  std::unique_ptr<httplib::Server> server;
  std::thread thread;

  bool authorised(const httplib::Request& req) { return core.sessions.valid(cookie_token(req)); }

  void login(const httplib::Request& req, httplib::Response& res) {
    std::string user, password;
    const json body = json::parse(req.body, nullptr, false);
    if (body.is_object() && body.contains("user") && body["user"].is_string() && body.contains("password") &&
        body["password"].is_string()) {
      user = body["user"].get<std::string>();
      password = body["password"].get<std::string>();
    } else {
      user = req.get_param_value("user");
      password = req.get_param_value("password");
    }
    if (user.empty() || !core.users.check(user, password)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // slows guessing
      send_json(res, {{"error", "wrong user or password"}}, 401);
      return;
    }
    const std::string token = core.sessions.create(user);
    std::string cookie = std::string(kCookie) + "=" + token + "; Path=/; HttpOnly; SameSite=Strict";
    if (core.request.tls_cert) cookie += "; Secure";
    res.set_header("Set-Cookie", cookie);
    send_json(res, {{"user", user}, {"incident", core.request.incident}});
  }

  json units_json() {
    std::map<std::string, ResendPlanner::View> resend;
    {
      std::lock_guard<std::mutex> lock(core.resend_mu);
      resend = core.resend;
    }
    json units = json::array();
    for (const auto& u : core.store.units()) {
      json j = {{"name", u.name}, {"online", u.online}, {"status_reason", u.status_reason},
                {"first_recv_ns", u.first_recv_ns}, {"last_recv_ns", u.last_recv_ns}, {"samples", u.samples},
                {"events", u.events}, {"last_seq", u.last_seq}, {"alarms", json::array()}};
      if (u.latest) j["latest"] = state_obj(*u.latest);
      // Seqs not in the store: being asked for (missing) and given up (gaps, docs/telemetry.md "Resend").
      j["missing"] = 0;
      j["resend_requests"] = 0;
      if (const auto it = resend.find(u.name); it != resend.end()) {
        j["missing"] = it->second.missing;
        j["resend_requests"] = it->second.requests;
      }
      j["gaps"] = json::array();
      for (const auto& g : core.store.gaps(u.name))
        j["gaps"].push_back({{"from", g.range.from}, {"to", g.range.to}, {"reason", g.reason}, {"recorded_ns", g.recorded_ns}});
      units.push_back(std::move(j));
    }
    json alarms = json::array();
    for (const auto& a : core.store.alarms(true)) {
      alarms.push_back({{"id", a.id}, {"unit", a.unit}, {"kind", a.kind}, {"raised_ns", a.raised_ns}, {"detail", a.detail}});
      for (auto& u : units)
        if (u["name"] == a.unit) u["alarms"].push_back(a.kind);
    }
    const auto now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                         std::chrono::system_clock::now().time_since_epoch()).count();
    return {{"incident", core.request.incident}, {"server_wall_ns", core.request.wall_clock_ns ? core.request.wall_clock_ns() : now},
            {"broker_connected", core.broker_connected.load()}, {"units", units}, {"alarms", alarms}};
  }

  void track(const httplib::Request& req, httplib::Response& res) {
    const std::string unit = req.matches[1];
    if (!io::telemetry::valid_name(unit)) return send_json(res, {{"error", "bad unit name"}}, 400);
    const auto after = param_u64(req, "after", 0);
    const auto limit = std::min<std::uint64_t>(param_u64(req, "limit", 200000), 1'000'000);
    const auto rows = core.store.track(unit, after, static_cast<std::size_t>(limit));
    if (rows.empty() && after == 0) {
      bool known = false;
      for (const auto& u : core.store.units()) known = known || u.name == unit;
      if (!known) return send_json(res, {{"error", "no unit '" + unit + "'"}}, 404);
    }
    json out = json::array();
    for (const auto& r : rows) {
      const auto& m = r.state;
      const auto e = io::telemetry::ellipse_1sigma(m.cov_xy_m2[0], m.cov_xy_m2[1], m.cov_xy_m2[2]);
      out.push_back({m.seq, m.t_ns, r.recv_ns, m.p_nb_n[0], m.p_nb_n[1], m.heading_deg, e.a_m, e.b_m, e.angle_deg,
                     m.still ? 1 : 0});
    }
    send_json(res, {{"unit", unit},
                    {"columns", {"seq", "t_ns", "recv_ns", "x_m", "y_m", "heading_deg", "a_m", "b_m", "angle_deg", "still"}},
                    {"rows", out}});
  }

  json alarms_json() {
    json out = json::array();
    for (const auto& a : core.store.alarms(false)) {
      json j = {{"id", a.id}, {"unit", a.unit}, {"kind", a.kind}, {"raised_ns", a.raised_ns}, {"detail", a.detail}};
      j["cleared_ns"] = a.cleared_ns ? json(*a.cleared_ns) : json(nullptr);
      out.push_back(std::move(j));
    }
    json events = json::array();
    for (const auto& e : core.store.events("", 500))
      events.push_back({{"unit", e.event.unit}, {"seq", e.event.seq}, {"t_ns", e.event.t_ns}, {"recv_ns", e.recv_ns},
                        {"kind", e.event.kind}, {"detail", e.event.detail}});
    return {{"alarms", out}, {"events", events}};
  }

  json stats_json() {
    json reasons = json::object();
    for (const auto& [r, n] : core.store.rejections()) reasons[r] = n;
    std::lock_guard<std::mutex> lock(core.counters_mu);
    return {{"accepted", core.counters.accepted}, {"duplicates", core.counters.duplicates},
            {"rejected", core.counters.rejected}, {"alarms_raised", core.counters.alarms_raised},
            {"overflow", core.overflow.load()}, {"stored_states", core.store.total_states()},
            {"rejections_total", reasons}, {"broker_connected", core.broker_connected.load()},
            {"broker_subscribed", core.broker_subscribed.load()},
            {"broker_refused_rc", core.broker_refused.load()}, {"resend_requests", core.counters.resend_requests},
            {"gap_seqs", core.counters.gap_seqs}};
  }

  void events(httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    auto after = std::make_shared<std::uint64_t>(core.hub.newest());
    res.set_chunked_content_provider("text/event-stream", [this, after](std::size_t, httplib::DataSink& sink) {
      if (core.hub.closed()) return false;
      auto frames = core.hub.wait(*after, std::chrono::milliseconds(1000));
      if (frames.empty()) frames.push_back(": keep-alive\n\n");
      for (const auto& f : frames)
        if (!sink.write(f.data(), f.size())) return false;
      return !core.hub.closed();
    });
  }

  void routes() {
    auto& s = *server;
    s.set_payload_max_length(64 * 1024);
    s.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      res.set_header("X-Content-Type-Options", "nosniff");
      res.set_header("Content-Security-Policy", "default-src 'self'; img-src 'self' data:; style-src 'self'");
      if (req.path.rfind("/api/", 0) == 0 && !authorised(req)) {
        send_json(res, {{"error", "login required"}}, 401);
        return httplib::Server::HandlerResponse::Handled;
      }
      return httplib::Server::HandlerResponse::Unhandled;
    });
    s.Post("/login", [this](const httplib::Request& req, httplib::Response& res) { login(req, res); });
    s.Post("/logout", [this](const httplib::Request& req, httplib::Response& res) {
      core.sessions.remove(cookie_token(req));
      res.set_header("Set-Cookie", std::string(kCookie) + "=; Path=/; Max-Age=0");
      send_json(res, {{"ok", true}});
    });
    s.Get("/api/units", [this](const httplib::Request&, httplib::Response& res) { send_json(res, units_json()); });
    s.Get(R"(/api/units/([^/]+)/track)", [this](const httplib::Request& req, httplib::Response& res) { track(req, res); });
    s.Get("/api/alarms", [this](const httplib::Request&, httplib::Response& res) { send_json(res, alarms_json()); });
    s.Get("/api/stats", [this](const httplib::Request&, httplib::Response& res) { send_json(res, stats_json()); });
    s.Get("/api/events", [this](const httplib::Request&, httplib::Response& res) { events(res); });
    s.Get(R"(/[a-z.]*)", [](const httplib::Request& req, httplib::Response& res) {
      const WebAsset* a = find_web_asset(req.path);
      if (a == nullptr) {
        res.status = 404;
        return;
      }
      res.set_content(std::string(a->body), std::string(a->content_type));
    });
  }
};

HttpFrontEnd::HttpFrontEnd(ServeCore& core) : impl_(std::make_unique<Impl>(core)) {}

HttpFrontEnd::~HttpFrontEnd() { stop(); }

int HttpFrontEnd::start() {
  const auto& r = impl_->core.request;
  if (r.tls_cert) {
    auto ssl = std::make_unique<httplib::SSLServer>(r.tls_cert->c_str(), r.tls_key->c_str());
    if (!ssl->is_valid()) throw RequestError("tls_cert", "cannot load the certificate/key pair '" + r.tls_cert->string() + "'");
    impl_->server = std::move(ssl);
  } else {
    impl_->server = std::make_unique<httplib::Server>();
  }
  impl_->routes();
  int port = r.http_port;
  if (port == 0) {
    port = impl_->server->bind_to_any_port(r.http_host.c_str());
    if (port <= 0) throw RequestError("http_host", "cannot listen on " + r.http_host);
  } else if (!impl_->server->bind_to_port(r.http_host.c_str(), port)) {
    throw RequestError("http_port", "cannot listen on " + r.http_host + ":" + std::to_string(port));
  }
  impl_->thread = std::thread([this] { impl_->server->listen_after_bind(); });
  return port;
}

void HttpFrontEnd::stop() {
  if (impl_->server) impl_->server->stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

}  // namespace memsnav::app::detail
