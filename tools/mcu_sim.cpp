// memsnav-mcu-sim: a simulated microcontroller (the report's Robostix role). It samples a memsnav source
// (the simulator by default) on a regular timer and streams the serial line protocol v1
// (docs/serial-protocol.md) onto a serial port, or onto a socat pseudo-terminal pair it creates itself,
// with fault injection, so the serial source can be tested end to end without hardware. The source's
// samples are taken in order and stamped by the simulated timer (--rate); the source's own clock (the
// simulator's 0.165 s test-bed timing) is not used, so a moving scenario plays at rate x 0.165 speed.
// A separate executable, not a memsnav subcommand: it plays the device, not the host tool, and is
// not installed (it lives in the build tree next to bin/memsnav for the tests and for demos).
//
//   memsnav-mcu-sim (--pty LINK | --port PATH) [--source SPEC] [--rate HZ] [--frames N] [--seed N]
//                   [--adc-bits B] [--header-every N] [--corrupt-every N] [--drop-bytes-every N]
//                   [--garbage N] [--disconnect-after S --reconnect-after S] [--seq-start N]
//                   [--clock-start-us N] [--log FILE] [--linger S]
// --pty LINK: runs `socat PTY,raw,echo=0,link=LINK PTY,raw,echo=0,link=LINK.mcu` and writes to LINK.mcu;
// the host opens serial:LINK. A disconnect kills socat (both links vanish, as an unplugged USB adapter
// does) and a reconnect starts it again. Prints "ready LINK" once the port is up, and a JSON summary
// line at the end. --log FILE: one line per sample frame "SEQ FATE" (sent, corrupt, dropped, offline)
// and "disconnect SEQ" / "reconnect SEQ" lines.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "memsnav/core/error.hpp"
#include "memsnav/core/serial_protocol.hpp"
#include "memsnav/io/serial_port.hpp"
#include "memsnav/io/sources.hpp"

extern char** environ;

namespace {
volatile std::sig_atomic_t g_stop = 0;  // SIGTERM/SIGINT: stop streaming, stop socat, print the summary
void on_signal(int) { g_stop = 1; }

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;
using memsnav::io::SerialPort;
using memsnav::serial::DeviceHeader;
using memsnav::serial::SampleRecord;

struct Options {
  std::string pty, port, source = "sim:stationary", log;
  double rate_hz = 100.0;
  std::uint64_t frames = 0, seed = 1, header_every = 0, corrupt_every = 0, drop_every = 0, garbage = 0;
  int adc_bits = 10, baud = 115200;
  double disconnect_after_s = -1.0, reconnect_after_s = 1.0, linger_s = 0.0;
  std::uint32_t seq_start = 0, clock_start_us = 0;
};

struct Counts {
  std::uint64_t frames = 0, sent = 0, corrupt = 0, dropped = 0, offline = 0, disconnects = 0, reconnects = 0;
};

// The socat pair of --pty.
class PtyPair {
 public:
  explicit PtyPair(std::string link) : link_(std::move(link)) {}
  ~PtyPair() { stop(); }
  std::string device_side() const { return link_ + ".mcu"; }
  bool start() {
    const std::string a = "PTY,raw,echo=0,link=" + link_, b = "PTY,raw,echo=0,link=" + device_side();
    std::vector<char*> argv = {const_cast<char*>("socat"), const_cast<char*>(a.c_str()), const_cast<char*>(b.c_str()), nullptr};
    if (posix_spawnp(&pid_, "socat", nullptr, nullptr, argv.data(), environ) != 0) return false;
    const auto until = Clock::now() + std::chrono::seconds(10);
    while (Clock::now() < until) {  // socat makes the links once both ptys exist
      std::error_code ec;
      if (fs::exists(link_, ec) && fs::exists(device_side(), ec)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }
  void stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    int st = 0;
    waitpid(pid_, &st, 0);
    pid_ = -1;
  }

 private:
  std::string link_;
  pid_t pid_ = -1;
};

DeviceHeader make_header(const memsnav::Source& src, const Options& o, std::uint32_t period_us) {
  DeviceHeader h;
  h.adc_bits = o.adc_bits;
  h.period_us = period_us;
  h.device = "memsnav-mcu-sim";
  h.profile = src.info().profile;
  for (const auto& c : src.layout().channels) h.channels.push_back(c.name);
  if (h.channels.size() > memsnav::serial::kMaxChannels) throw std::invalid_argument("source has more than 32 channels");
  return h;
}

SampleRecord make_sample(const memsnav::Frame& f, std::size_t n, int adc_bits, std::uint32_t seq, std::uint32_t t_us) {
  SampleRecord s;
  s.seq = seq;
  s.t_us = t_us;
  s.n = static_cast<std::uint8_t>(n);
  const std::int32_t top = (1 << adc_bits) - 1;
  s.saturated = f.saturated;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = std::round(f.value[i]);
    const std::int32_t c = v <= 0.0 ? 0 : v >= top ? top : static_cast<std::int32_t>(v);
    if (c == 0 || c == top) s.saturated |= 1U << i;
    s.counts[i] = c;
  }
  return s;
}

class Streamer {
 public:
  Streamer(const Options& o, std::ostream* log) : o_(o), log_(log), rng_(o.seed) {}

  bool connect() {
    std::string msg;
    if (!o_.pty.empty()) {
      if (!pty_) pty_ = std::make_unique<PtyPair>(o_.pty);
      if (!pty_->start()) {
        std::cerr << "memsnav-mcu-sim: cannot start socat for " << o_.pty << "\n";
        return false;
      }
      if (port_.open(pty_->device_side(), o_.baud, msg) != memsnav::io::SerialOpenError::none) {
        std::cerr << "memsnav-mcu-sim: " << pty_->device_side() << ": " << msg << "\n";
        return false;
      }
      return true;
    }
    if (port_.open(o_.port, o_.baud, msg) != memsnav::io::SerialOpenError::none) {
      std::cerr << "memsnav-mcu-sim: " << o_.port << ": " << msg << "\n";
      return false;
    }
    return true;
  }
  void disconnect() {
    port_.close();
    if (pty_) pty_->stop();
  }
  bool write(const std::vector<std::uint8_t>& b) {
    return port_.write_all(b.data(), b.size(), std::chrono::milliseconds(2000)) == static_cast<long>(b.size());
  }
  void garbage(std::uint64_t n) {
    std::vector<std::uint8_t> g(n);
    for (auto& x : g) x = static_cast<std::uint8_t>(rng_() & 0xFF);
    write(g);
  }
  // Apply the faults for sample number k (1-based) and return its fate.
  const char* damage(std::uint64_t k, std::vector<std::uint8_t>& b) {
    if (o_.corrupt_every > 0 && k % o_.corrupt_every == 0) {
      b[rng_() % b.size()] ^= static_cast<std::uint8_t>(1U + rng_() % 255U);
      return "corrupt";
    }
    if (o_.drop_every > 0 && k % o_.drop_every == 0) {
      b.erase(b.begin() + static_cast<std::ptrdiff_t>(rng_() % b.size()));
      return "dropped";
    }
    return "sent";
  }
  void logline(const std::string& s) {
    if (log_) *log_ << s << "\n";
  }

 private:
  const Options& o_;
  std::ostream* log_;
  std::mt19937_64 rng_;
  SerialPort port_;
  std::unique_ptr<PtyPair> pty_;
};

int run(const Options& o) {
  memsnav::io::SourceOptions so;
  so.seed = o.seed;
  so.frames_hint = o.frames;  // the source keeps its own clock: the microcontroller's timer re-times its samples
  auto src = memsnav::io::open_source(o.source, so);
  const auto period_us = static_cast<std::uint32_t>(std::llround(1e6 / o.rate_hz));
  const DeviceHeader header = make_header(*src, o, period_us);
  const std::uint64_t header_every = o.header_every > 0 ? o.header_every : std::max<std::uint64_t>(1, static_cast<std::uint64_t>(o.rate_hz));
  std::ofstream logf;
  if (!o.log.empty()) logf.open(o.log);
  Streamer st(o, o.log.empty() ? nullptr : &logf);
  if (!st.connect()) return 1;
  std::cout << "ready " << (o.pty.empty() ? o.port : o.pty) << std::endl;
  if (o.garbage > 0) st.garbage(o.garbage);

  Counts c;
  std::vector<std::uint8_t> hb, b;
  memsnav::serial::encode_header(header, hb);
  bool online = st.write(hb);
  const auto start = Clock::now();
  Clock::time_point offline_until{};
  bool disconnected_once = false;
  memsnav::Frame f;
  for (std::uint64_t k = 0; (o.frames == 0 || k < o.frames) && !g_stop && src->next(f); ++k) {
    const auto due = start + std::chrono::microseconds(static_cast<std::int64_t>(k) * period_us);
    std::this_thread::sleep_until(due);  // the microcontroller's sample timer
    const std::uint32_t seq = o.seq_start + static_cast<std::uint32_t>(k);
    const std::uint32_t t_us = o.clock_start_us + static_cast<std::uint32_t>(k * period_us);
    ++c.frames;
    if (!disconnected_once && o.disconnect_after_s >= 0.0 &&
        std::chrono::duration<double>(Clock::now() - start).count() >= o.disconnect_after_s) {
      disconnected_once = true;
      st.logline("disconnect " + std::to_string(seq));
      st.disconnect();
      ++c.disconnects;
      online = false;
      offline_until = Clock::now() + std::chrono::microseconds(static_cast<std::int64_t>(o.reconnect_after_s * 1e6));
    }
    if (!online && disconnected_once && Clock::now() >= offline_until && c.reconnects < c.disconnects) {
      if (!st.connect()) return 1;
      ++c.reconnects;
      st.logline("reconnect " + std::to_string(seq));
      online = st.write(hb);
    }
    if (!online) {
      ++c.offline;
      st.logline(std::to_string(seq) + " offline");
      continue;
    }
    b.clear();
    if (k > 0 && k % header_every == 0) memsnav::serial::encode_header(header, b);
    std::vector<std::uint8_t> s;
    memsnav::serial::encode_sample(make_sample(f, header.channels.size(), o.adc_bits, seq, t_us), false, s);
    const char* fate = st.damage(k + 1, s);
    b.insert(b.end(), s.begin(), s.end());
    if (!st.write(b)) {  // the host went away (closed the pty): stop like an unplugged device would
      st.logline(std::to_string(seq) + " offline");
      ++c.offline;
      break;
    }
    st.logline(std::to_string(seq) + " " + fate);
    if (fate[0] == 's') ++c.sent;
    else if (fate[0] == 'c') ++c.corrupt;
    else ++c.dropped;
  }
  if (logf.is_open()) logf.flush();
  std::cout << "{\"frames\":" << c.frames << ",\"sent\":" << c.sent << ",\"corrupt\":" << c.corrupt
            << ",\"dropped\":" << c.dropped << ",\"offline\":" << c.offline << ",\"disconnects\":" << c.disconnects
            << ",\"reconnects\":" << c.reconnects << "}" << std::endl;
  // Keep the line up so the host can read the last frames (socat and the ptys go when we exit).
  const auto linger_until = Clock::now() + std::chrono::microseconds(static_cast<std::int64_t>(o.linger_s * 1e6));
  while (!g_stop && Clock::now() < linger_until) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"memsnav-mcu-sim: a simulated microcontroller streaming the memsnav serial protocol v1"};
  auto* pty = app.add_option("--pty", o.pty, "create a socat pty pair; the host opens serial:LINK");
  app.add_option("--port", o.port, "write to this serial port instead")->excludes(pty);
  app.add_option("--source", o.source, "what the microcontroller samples (any memsnav source spec)");
  app.add_option("--rate", o.rate_hz, "sample rate, Hz")->check(CLI::Range(0.1, 20000.0));
  app.add_option("--frames", o.frames, "stop after N samples (0: when the source ends)");
  app.add_option("--seed", o.seed, "simulator and fault seed");
  app.add_option("--adc-bits", o.adc_bits, "ADC resolution, bits")->check(CLI::Range(1, 16));
  app.add_option("--baud", o.baud, "line speed, bits/s");
  app.add_option("--header-every", o.header_every, "repeat the header frame every N samples (0: once a second)");
  app.add_option("--corrupt-every", o.corrupt_every, "flip bits of one byte in every Nth sample frame");
  app.add_option("--drop-bytes-every", o.drop_every, "drop one byte of every Nth sample frame");
  app.add_option("--garbage", o.garbage, "random bytes before the first frame");
  app.add_option("--disconnect-after", o.disconnect_after_s, "disconnect once after S seconds");
  app.add_option("--reconnect-after", o.reconnect_after_s, "reconnect S seconds after the disconnect");
  app.add_option("--seq-start", o.seq_start, "first sequence number (wrap tests)");
  app.add_option("--clock-start-us", o.clock_start_us, "first clock value, us (wrap tests)");
  app.add_option("--log", o.log, "per-frame fate log");
  app.add_option("--linger", o.linger_s, "keep the port open S seconds after the last frame (until SIGTERM)");
  CLI11_PARSE(app, argc, argv);
  if (o.pty.empty() && o.port.empty()) {
    std::cerr << "memsnav-mcu-sim: give --pty LINK or --port PATH\n";
    return 64;
  }
  signal(SIGPIPE, SIG_IGN);
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  try {
    return run(o);
  } catch (const memsnav::InputError& e) {
    std::cerr << "memsnav-mcu-sim: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "memsnav-mcu-sim: " << e.what() << "\n";
    return 70;
  }
}
