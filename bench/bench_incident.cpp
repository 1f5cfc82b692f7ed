// End-to-end load benchmark of the incident command (issue 11, docs/telemetry.md "Load"): a real mosquitto
// on a loopback port (passwords + ACL, as the tests use), app::serve in-process on a free port, N
// UnitPublisher units at R Hz for D s, and a logged-in client reading the page's live stream
// (/api/events, server-sent events) as the page does. Per state message it measures the latency from
// the unit's publish wall time (the message's wall_ns, same clock) to the arrival of its SSE frame.
// First, in the same run, a baseline: one unit at --baseline-rate Hz (unloaded); the load p99 is also
// printed as a ratio to the baseline p99. Not a Google Benchmark: one long run printing its figures.
//   build/release/bin/memsnav_bench_incident --units 100 --rate 10 --duration 60
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/utsname.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "baselines.hpp"
#include "http_client.hpp"
#include "memsnav/app/serve.hpp"
#include "memsnav/io/mqtt.hpp"
#include "memsnav/io/users.hpp"
#include "mosquitto_broker.hpp"
#include "scratch.hpp"
#include "serve_runner.hpp"
#include "wait_for.hpp"

namespace io = memsnav::io;
namespace app = memsnav::app;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

struct Options {
  int units = 10;                 ///< load units
  double rate_hz = 10;            ///< states per second per unit, Hz
  double duration_s = 10;         ///< load phase, s
  double baseline_rate_hz = 1;    ///< the single unloaded unit, Hz
  double baseline_duration_s = 10;  ///< s
};

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// VmRSS / VmHWM of a process in kB (pid 0: this process); 0 when unreadable.
long proc_status_kb(pid_t pid, const char* key) {
  std::ifstream in(pid == 0 ? std::string("/proc/self/status") : "/proc/" + std::to_string(pid) + "/status");
  const std::string k = std::string(key) + ":";
  for (std::string line; std::getline(in, line);)
    if (line.rfind(k, 0) == 0) return std::stol(line.substr(k.size()));
  return 0;
}

double cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

/// Reads /api/events (chunked server-sent events) and records, per state frame, (unit, seq) and the
/// latency receive wall time - wall_ns of the message, ms.
class SseReader {
 public:
  SseReader(int port, const std::string& cookie) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    timeval tv{0, 200'000};  // lets the thread see stop_ while the stream is quiet
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) throw std::runtime_error("SSE connect failed");
    const std::string req = "GET /api/events HTTP/1.1\r\nHost: 127.0.0.1\r\nAccept: text/event-stream\r\nCookie: " +
                            cookie + "\r\n\r\n";
    (void)!::write(fd_, req.data(), req.size());
    thread_ = std::thread([this] { loop(); });
  }
  ~SseReader() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    ::close(fd_);
  }
  SseReader(const SseReader&) = delete;
  SseReader& operator=(const SseReader&) = delete;

  /// Latencies in 0.1 ms bins up to 10 s (above: the last bin) and a seen flag per (unit, seq): memory
  /// fixed before the load starts, so the process RSS measured during the load is the server's and the
  /// clients', not the bench's bookkeeping.
  static constexpr std::size_t kBins = 100'000;
  static constexpr double kBinMs = 0.1;
  struct Seen {
    std::vector<std::uint32_t> histogram = std::vector<std::uint32_t>(kBins, 0);
    std::map<std::string, std::vector<char>> seen;  ///< unit -> flag per seq
    std::uint64_t distinct = 0, repeated = 0, unexpected = 0;
    double max_ms = 0;
  };
  /// Starts a phase: the units expected and their largest seq; returns what the last phase saw.
  Seen expect(const std::vector<std::string>& units, std::uint64_t max_seq) {
    Seen fresh;
    for (const auto& u : units) fresh.seen[u].assign(max_seq + 1, 0);
    std::lock_guard<std::mutex> lock(mu_);
    std::swap(fresh, seen_);
    return fresh;
  }
  std::uint64_t distinct() {
    std::lock_guard<std::mutex> lock(mu_);
    return seen_.distinct;
  }
  bool ok() const { return ok_; }

 private:
  void loop() {
    std::string raw, text;
    bool headers = false, chunked = false;
    char buf[65536];
    while (!stop_) {
      const ssize_t n = ::read(fd_, buf, sizeof buf);
      const std::int64_t now = wall_ns();  // the moment the page would have the frame
      if (n == 0) break;
      if (n < 0) continue;  // timeout
      raw.append(buf, static_cast<std::size_t>(n));
      if (!headers) {
        const auto he = raw.find("\r\n\r\n");
        if (he == std::string::npos) continue;
        const std::string head = raw.substr(0, he);
        ok_ = head.find(" 200 ") != std::string::npos;
        chunked = head.find("chunked") != std::string::npos;
        raw.erase(0, he + 4);
        headers = true;
      }
      if (chunked) {
        for (;;) {  // size CRLF data CRLF
          const auto le = raw.find("\r\n");
          if (le == std::string::npos) break;
          const std::size_t size = std::stoul(raw.substr(0, le), nullptr, 16);
          if (raw.size() < le + 2 + size + 2) break;
          text.append(raw, le + 2, size);
          raw.erase(0, le + 2 + size + 2);
        }
      } else {
        text += raw;
        raw.clear();
      }
      frames(text, now);
    }
  }

  void frames(std::string& text, std::int64_t now) {
    std::size_t pos;
    while ((pos = text.find("\n\n")) != std::string::npos) {
      const std::string frame = text.substr(0, pos);
      text.erase(0, pos + 2);
      if (frame.find("event: state\n") == std::string::npos) continue;
      const auto d = frame.find("data: ");
      if (d == std::string::npos) continue;
      const json j = json::parse(frame.substr(d + 6), nullptr, false);
      if (!j.is_object()) continue;
      const std::string unit = j.value("unit", std::string());
      const auto seq = j.value("seq", std::uint64_t{0});
      const double ms = static_cast<double>(now - j.value("wall_ns", std::int64_t{0})) * 1e-6;
      std::lock_guard<std::mutex> lock(mu_);
      const auto it = seen_.seen.find(unit);
      if (it == seen_.seen.end() || seq >= it->second.size()) {
        ++seen_.unexpected;
        continue;
      }
      if (it->second[seq] != 0) {
        ++seen_.repeated;
        continue;
      }
      it->second[seq] = 1;
      ++seen_.distinct;
      seen_.max_ms = std::max(seen_.max_ms, ms);
      ++seen_.histogram[std::min(kBins - 1, static_cast<std::size_t>(std::max(0.0, ms) / kBinMs))];
    }
  }

  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::atomic<bool> ok_{false};
  std::thread thread_;
  std::mutex mu_;
  Seen seen_;
};

std::unique_ptr<io::UnitPublisher> make_unit(const std::string& url, const std::string& name) {
  io::MqttOptions o;
  o.password = name + "-pw";
  io::UnitPublisher::Options opt;
  opt.incident = "bench";
  opt.unit = name;
  opt.navigator = "planar";
  opt.rate_hz = 0.0;  // the bench paces; every state goes out
  return std::make_unique<io::UnitPublisher>(io::parse_broker_url(url), o, opt);
}

/// Publishes k = 0..count-1 states of every unit at `rate_hz`, unit i offset by i/(N rate) within each
/// period (units are not synchronised). Returns the largest lateness against the schedule, ms.
double paced_publish(std::vector<std::unique_ptr<io::UnitPublisher>>& units, double rate_hz, long count,
                     const std::function<void()>& every_second) {
  const auto t0 = std::chrono::steady_clock::now() + 100ms;
  const double n = static_cast<double>(units.size());
  double late_ms = 0;
  auto next_tick = t0;
  for (long k = 0; k < count; ++k) {
    for (std::size_t i = 0; i < units.size(); ++i) {
      const auto due = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                std::chrono::duration<double>((static_cast<double>(k) + static_cast<double>(i) / n) / rate_hz));
      std::this_thread::sleep_until(due);
      const auto now = std::chrono::steady_clock::now();
      late_ms = std::max(late_ms, std::chrono::duration<double, std::milli>(now - due).count());
      const double t = static_cast<double>(k) / rate_hz;
      io::UnitTelemetryState s;
      s.t_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
      s.p_nb_n[0] = 1.0 * t;  // walking forward at 1 m/s, one lane per unit
      s.p_nb_n[1] = 2.0 * static_cast<double>(i);
      s.v_nb_n[0] = 1.0;
      s.cov_xy_m2[0] = s.cov_xy_m2[2] = 0.01 + 0.001 * t;
      s.battery_frac = 0.9;
      units[i]->on_state(s);
      if (now >= next_tick) {
        every_second();
        next_tick = now + 1s;
      }
    }
  }
  return late_ms;
}

struct Percentiles {
  double p50 = 0, p95 = 0, p99 = 0, max = 0;
  std::size_t n = 0;
};

/// Nearest-rank percentiles of the histogram (upper edge of the bin), ms.
Percentiles percentiles(const SseReader::Seen& seen) {
  Percentiles p;
  p.n = seen.distinct;
  p.max = seen.max_ms;
  if (p.n == 0) return p;
  const auto at = [&](double q) {
    const auto rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(p.n))));
    std::uint64_t cum = 0;
    for (std::size_t b = 0; b < seen.histogram.size(); ++b) {
      cum += seen.histogram[b];
      if (cum >= rank) return std::min(p.max, static_cast<double>(b + 1) * SseReader::kBinMs);
    }
    return p.max;
  };
  p.p50 = at(0.50);
  p.p95 = at(0.95);
  p.p99 = at(0.99);
  return p;
}

void print_latency(const char* what, const Percentiles& p) {
  std::printf("%s latency publish -> SSE frame (%zu states): p50 %.1f ms, p95 %.1f ms, p99 %.1f ms, max %.1f ms\n",
              what, p.n, p.p50, p.p95, p.p99, p.max);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const double v = std::stod(argv[i + 1]);
    if (k == "--units") o.units = static_cast<int>(v);
    else if (k == "--rate") o.rate_hz = v;
    else if (k == "--duration") o.duration_s = v;
    else if (k == "--baseline-rate") o.baseline_rate_hz = v;
    else if (k == "--baseline-duration") o.baseline_duration_s = v;
    else throw std::invalid_argument("unknown option " + k);
  }
  if (o.units < 1 || o.units > 1000 || !(o.rate_hz > 0) || !(o.duration_s > 0) || !(o.baseline_rate_hz > 0) ||
      !(o.baseline_duration_s > 0))
    throw std::invalid_argument("--units 1..1000, rates and durations > 0");
  return o;
}

std::string machine() {
  utsname u{};
  ::uname(&u);
  return std::string(u.sysname) + " " + u.release + " " + u.machine + ", " +
         std::to_string(std::thread::hardware_concurrency()) + " CPUs";
}

int run(const Options& opt) {
  std::printf("CPU: %s (%s); machine: %s\n", memsnav::bench::cpu_model().c_str(),
              memsnav::bench::compiled_isa().c_str(), machine().c_str());
  std::printf("load: %d units x %.3g Hz x %.3g s; baseline: 1 unit x %.3g Hz x %.3g s\n", opt.units, opt.rate_hz,
              opt.duration_s, opt.baseline_rate_hz, opt.baseline_duration_s);
  std::fflush(stdout);
  memsnav::test::ScratchDir dir("bench-incident");
  std::map<std::string, std::string> users = {{"command-post", "cp-secret"}, {"base", "base-pw"}};
  std::vector<std::string> names;
  for (int i = 0; i < opt.units; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "U%03d", i);
    names.emplace_back(name);
    users[name] = std::string(name) + "-pw";
  }
  memsnav::test::MosquittoBroker broker(dir.path(), users);

  const auto req = memsnav::test::local_serve_request(dir.path(), broker.url(), users.at("command-post"), "bench");
  memsnav::test::ServeRunner srv(req);
  const int port = srv.port();
  const std::string cookie = memsnav::test::login_cookie(port);
  SseReader sse(port, cookie);
  if (!memsnav::test::wait_for([&] { return sse.ok(); }, 5s)) throw std::runtime_error("SSE stream not opened");
  const auto stats = [&] {
    return json::parse(memsnav::test::http_request(port, "GET", "/api/stats", cookie).body, nullptr, false);
  };

  // Baseline: one unit, unloaded.
  std::vector<std::unique_ptr<io::UnitPublisher>> base;
  base.push_back(make_unit(broker.url(), "base"));
  if (!memsnav::test::wait_for([&] { return base[0]->connected(); }, 10s)) throw std::runtime_error("base unit did not connect");
  const long base_count = std::lround(opt.baseline_rate_hz * opt.baseline_duration_s);
  sse.expect({"base"}, static_cast<std::uint64_t>(base_count));
  paced_publish(base, opt.baseline_rate_hz, base_count, [] {});
  base[0]->flush(10s);
  memsnav::test::wait_for([&] { return sse.distinct() >= static_cast<std::uint64_t>(base_count); }, 10s);
  const long count = std::lround(opt.rate_hz * opt.duration_s);
  const auto base_seen = sse.expect(names, static_cast<std::uint64_t>(count));
  const auto base_p = percentiles(base_seen);

  // Load: every unit connected first.
  std::vector<std::unique_ptr<io::UnitPublisher>> units;
  for (const auto& n : names) units.push_back(make_unit(broker.url(), n));
  if (!memsnav::test::wait_for([&] {
        return std::all_of(units.begin(), units.end(), [](const auto& u) { return u->connected(); });
      }, 60s))
    throw std::runtime_error("not every unit connected");
  std::this_thread::sleep_for(500ms);  // the online statuses are in
  const long rss_start = proc_status_kb(0, "VmRSS"), broker_start = proc_status_kb(broker.pid(), "VmRSS");
  long rss_peak = rss_start, broker_peak = broker_start;
  std::vector<long> rss_trace;
  rss_trace.reserve(static_cast<std::size_t>(opt.duration_s) + 16);
  const auto sample = [&] {
    const long r = proc_status_kb(0, "VmRSS"), b = proc_status_kb(broker.pid(), "VmRSS");
    rss_peak = std::max(rss_peak, r);
    broker_peak = std::max(broker_peak, b);
    rss_trace.push_back(r);
  };
  const double cpu0 = cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  const double late_ms = paced_publish(units, opt.rate_hz, count, sample);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu_load = cpu_seconds() - cpu0;
  bool all_acked = true;
  for (auto& u : units) all_acked = u->flush(30s) && all_acked;
  std::uint64_t produced = 0, acked = 0, resent = 0, dropped = 0;
  for (const auto& u : units) {
    const auto c = u->counters();
    produced += c.produced;
    acked += c.acknowledged;
    resent += c.resent;
    dropped += c.dropped;
  }
  memsnav::test::wait_for([&] { return sse.distinct() >= produced; }, 30s);
  sample();
  const auto load_seen = sse.expect({}, 0);
  const auto load_p = percentiles(load_seen);
  const json st = stats();
  const auto stored = st.value("stored_states", std::uint64_t{0});
  const auto stored_load = stored - base_seen.distinct;
  const long rss_end = proc_status_kb(0, "VmRSS"), hwm = proc_status_kb(0, "VmHWM");
  const long broker_end = proc_status_kb(broker.pid(), "VmRSS");

  std::printf("published %llu states in %.2f s (%.0f msg/s; schedule lateness max %.1f ms; this process %.2f CPU-s)\n",
              static_cast<unsigned long long>(produced), elapsed, static_cast<double>(produced) / elapsed, late_ms,
              cpu_load);
  std::printf("acknowledged (PUBACK) %llu, resent %llu, dropped by the units %llu, all acknowledged: %s\n",
              static_cast<unsigned long long>(acked), static_cast<unsigned long long>(resent),
              static_cast<unsigned long long>(dropped), all_acked ? "yes" : "no");
  std::printf("stored by the server %llu (+%zu baseline), duplicates %llu, overflow %llu\n",
              static_cast<unsigned long long>(stored_load), static_cast<std::size_t>(base_seen.distinct),
              static_cast<unsigned long long>(st.value("duplicates", std::uint64_t{0})),
              static_cast<unsigned long long>(st.value("overflow", std::uint64_t{0})));
  const long long lost = static_cast<long long>(produced) - static_cast<long long>(stored_load);
  const long long lost_page = static_cast<long long>(produced) - static_cast<long long>(load_seen.distinct);
  std::printf("lost (published - stored): %lld; missing on the page's stream: %lld (repeated %llu, unexpected %llu)\n",
              lost, lost_page, static_cast<unsigned long long>(load_seen.repeated),
              static_cast<unsigned long long>(load_seen.unexpected));
  print_latency("baseline", base_p);
  print_latency("load", load_p);
  std::printf("load p99 / baseline p99 = %.2f (load p50 / baseline p50 = %.2f); goal p99 < 500 ms: %s\n",
              base_p.p99 > 0 ? load_p.p99 / base_p.p99 : 0.0, base_p.p50 > 0 ? load_p.p50 / base_p.p50 : 0.0,
              load_p.p99 < 500 ? "met" : "NOT met");
  std::printf("process RSS (serve + %d units' clients + this bench) start %.1f MiB, end %.1f MiB, peak %.1f MiB "
              "(VmHWM %.1f MiB); broker RSS start %.1f, end %.1f, peak %.1f MiB\n",
              opt.units, static_cast<double>(rss_start) / 1024, static_cast<double>(rss_end) / 1024,
              static_cast<double>(rss_peak) / 1024, static_cast<double>(hwm) / 1024,
              static_cast<double>(broker_start) / 1024, static_cast<double>(broker_end) / 1024,
              static_cast<double>(broker_peak) / 1024);
  std::printf("process RSS every ~1 s, MiB:");
  for (std::size_t i = 0; i < rss_trace.size(); i += std::max<std::size_t>(1, rss_trace.size() / 12))
    std::printf(" %.1f", static_cast<double>(rss_trace[i]) / 1024);
  std::printf("\n");
  for (auto& u : units) u->stop(0ms);
  base[0]->stop(0ms);
  srv.stop();
  return lost == 0 && all_acked ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "memsnav_bench_incident: %s\n", e.what());
    return 2;
  }
}
