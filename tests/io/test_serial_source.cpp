// The serial: source end to end: bin/memsnav-mcu-sim streams the serial line protocol from the
// simulator onto a real socat pseudo-terminal pair, with injected corruption, dropped bytes, garbage
// and a disconnect/reconnect; the source's frames and drop counts are checked against the simulator's
// per-frame log and against the simulator itself. Also the clear errors: a port that does not exist,
// not a terminal, permission denied, a stream that never syncs, a silent device, a device that
// vanishes and does not come back.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_run.hpp"
#include "expect_error.hpp"
#include "memsnav/io/formats/serial.hpp"
#include "memsnav/io/sources.hpp"
#include "scratch.hpp"
#include "unprivileged.hpp"

extern char** environ;

using namespace memsnav;
using Clock = std::chrono::steady_clock;

namespace {

std::string mcu_sim_exe() { return (std::filesystem::path(MEMSNAV_EXE).parent_path() / "memsnav-mcu-sim").string(); }

// memsnav-mcu-sim as a child process; its stdout is read without blocking.
class McuSim {
 public:
  explicit McuSim(const std::vector<std::string>& options) {
    // Built by push_back: g++ 12 at -O3 reports a false -Wnull-dereference inside vector::insert of a
    // string at the front (the same GCC bug as in cmake/memsnav_options.cmake).
    std::vector<std::string> args;
    args.reserve(options.size() + 1);
    args.push_back(mcu_sim_exe());
    for (const auto& o : options) args.push_back(o);
    int fds[2];
    if (pipe(fds) != 0) return;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    close(fds[1]);
    out_fd_ = fds[0];
    fcntl(out_fd_, F_SETFL, O_NONBLOCK);
  }
  ~McuSim() { stop(); }
  // Wait (polling the pipe) until stdout holds `text`.
  bool wait_for(const std::string& text, std::chrono::milliseconds timeout) {
    const auto until = Clock::now() + timeout;
    while (out_.find(text) == std::string::npos) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
      if (left <= 0) return false;
      pollfd p{out_fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left)) > 0 && !drain()) return out_.find(text) != std::string::npos;
    }
    return true;
  }
  bool done() {
    drain();
    return out_.find("{\"frames\"") != std::string::npos;
  }
  void stop() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int st = 0;
      waitpid(pid_, &st, 0);
      pid_ = -1;
    }
    if (out_fd_ >= 0) {
      drain();
      close(out_fd_);
      out_fd_ = -1;
    }
  }
  const std::string& out() const { return out_; }

 private:
  bool drain() {  // false at end of file
    char buf[4096];
    for (;;) {
      const ssize_t n = read(out_fd_, buf, sizeof buf);
      if (n > 0) out_.append(buf, static_cast<std::size_t>(n));
      else return n < 0;
    }
  }
  pid_t pid_ = -1;
  int out_fd_ = -1;
  std::string out_;
};

struct SimLog {
  std::map<std::uint64_t, std::string> fate;  // by 32-bit sequence number as sent
  std::int64_t disconnect_seq = -1;
  std::int64_t last_sent = -1;  // in stream order (the 32-bit numbers may wrap)
};
SimLog read_log(const std::filesystem::path& p) {
  SimLog log;
  std::ifstream in(p);
  std::string a, b;
  while (in >> a >> b) {
    if (a == "disconnect") log.disconnect_seq = std::stoll(b);
    else if (a != "reconnect") {
      log.fate[std::stoull(a)] = b;
      if (b == "sent") log.last_sent = std::stoll(a);
    }
  }
  return log;
}

struct Received {
  std::vector<Frame> frames;
  std::set<std::uint64_t> seqs;
};

// Poll until the simulator has finished and its last sent frame has arrived (or `limit` passed).
Received receive(Source& src, McuSim& sim, const std::filesystem::path& log_path, std::chrono::seconds limit) {
  Received r;
  const auto until = Clock::now() + limit;
  std::int64_t last_sent = -2;
  Frame f;
  while (Clock::now() < until) {
    if (src.poll(f, std::chrono::milliseconds(50)) == PollStatus::frame) {
      r.frames.push_back(f);
      r.seqs.insert(f.seq);
    }
    if (last_sent == -2 && sim.done()) last_sent = read_log(log_path).last_sent;
    if (last_sent >= 0 && !r.frames.empty() && static_cast<std::int64_t>(r.frames.back().seq & 0xFFFFFFFFU) == last_sent) break;
  }
  return r;
}

// The simulator's counts, as the microcontroller rounds and clamps them (10-bit ADC).
std::vector<Frame> reference_frames(std::size_t n) {
  io::SourceOptions o;
  o.frames_hint = n;
  auto s = io::open_source("sim:stationary", o);
  std::vector<Frame> out;
  Frame f;
  while (out.size() < n && s->next(f)) {
    for (std::size_t i = 0; i < s->layout().size(); ++i) f.value[i] = std::clamp(std::round(f.value[i]), 0.0, 1023.0);
    out.push_back(f);
  }
  return out;
}

std::unique_ptr<io::SerialSource> open_serial(const std::string& spec) {
  auto s = io::open_source(spec);
  auto* p = dynamic_cast<io::SerialSource*>(s.get());
  if (p == nullptr) return nullptr;
  s.release();
  return std::unique_ptr<io::SerialSource>(p);
}

}  // namespace

TEST(SerialSource, StreamsTheSimulatorThroughAPtyAcrossSequenceAndClockWraps) {
  test::ScratchDir dir("serial-clean");
  const auto link = (dir / "tty").string(), log = (dir / "log").string();
  const std::uint32_t seq0 = 4294967000U;  // wraps after 296 frames; the clock after 483
  McuSim sim({"--pty", link, "--rate", "500", "--frames", "500", "--seq-start", std::to_string(seq0),
              "--clock-start-us", "4294000000", "--log", log, "--linger", "20"});
  ASSERT_TRUE(sim.wait_for("ready", std::chrono::seconds(10))) << sim.out();
  auto src = open_serial("serial:" + link + ",timeout_ms=5000");
  ASSERT_NE(src, nullptr);
  const auto ref = reference_frames(500);
  const auto ref_layout = io::open_source("sim:stationary")->layout();
  ASSERT_EQ(src->layout().size(), ref_layout.size());
  for (std::size_t c = 0; c < ref_layout.size(); ++c) EXPECT_EQ(src->layout().channels[c].name, ref_layout.channels[c].name);
  EXPECT_EQ(src->layout().channels[0].name, "acc_x_counts");
  EXPECT_EQ(src->layout().channels[2].name, "gyro_z_counts");
  EXPECT_DOUBLE_EQ(src->info().rate_hz, 500.0);
  EXPECT_EQ(src->info().profile, "testbed-2007");
  const Received r = receive(*src, sim, log, std::chrono::seconds(8));
  ASSERT_GT(r.frames.size(), 400U);
  for (std::size_t i = 1; i < r.frames.size(); ++i) {
    ASSERT_EQ(r.frames[i].seq, r.frames[i - 1].seq + 1) << i;
    ASSERT_EQ(r.frames[i].t_ns - r.frames[i - 1].t_ns, 2000000) << i;  // 2 ms, across the clock wrap
  }
  EXPECT_EQ(r.frames.back().seq, std::uint64_t{seq0} + 499U);  // unwrapped past 2^32
  for (const auto& f : r.frames) {
    const std::size_t k = f.seq - seq0;
    for (std::size_t c = 0; c < ref_layout.size(); ++c) ASSERT_EQ(f.value[c], ref[k].value[c]) << "frame " << k;
  }
  EXPECT_EQ(src->stats().dropped_frames, 0U);
  EXPECT_EQ(src->stats().frames, r.frames.size());
  EXPECT_EQ(src->decoder_stats().crc_errors, 0U);
}

TEST(SerialSource, CorruptionDroppedBytesAndGarbageLoseExactlyTheDamagedFrames) {
  test::ScratchDir dir("serial-faults");
  const auto link = (dir / "tty").string(), log = (dir / "log").string();
  McuSim sim({"--pty", link, "--rate", "400", "--frames", "400", "--corrupt-every", "7", "--drop-bytes-every", "11",
              "--garbage", "300", "--seed", "5", "--log", log, "--linger", "20"});
  ASSERT_TRUE(sim.wait_for("ready", std::chrono::seconds(10))) << sim.out();
  auto src = open_serial("serial:" + link + ",timeout_ms=5000");
  ASSERT_NE(src, nullptr);
  const Received r = receive(*src, sim, log, std::chrono::seconds(8));
  ASSERT_TRUE(sim.done());
  const SimLog sl = read_log(log);
  ASSERT_GT(r.frames.size(), 200U);
  const std::uint64_t first = *r.seqs.begin(), last = *r.seqs.rbegin();
  std::uint64_t damaged = 0, runs = 0;  // runs: stretches of consecutive damaged frames
  for (std::uint64_t s = first; s <= last; ++s) {
    const std::string& fate = sl.fate.at(s);
    if (fate == "sent") {
      EXPECT_TRUE(r.seqs.count(s)) << "sent frame " << s << " not received";
    } else {
      EXPECT_FALSE(r.seqs.count(s)) << fate << " frame " << s << " was received";
      if (damaged == 0 || sl.fate.at(s - 1) == "sent") ++runs;
      ++damaged;
    }
  }
  EXPECT_GT(damaged, 40U);
  EXPECT_EQ(src->stats().dropped_frames, damaged);
  EXPECT_EQ(src->stats().frames, r.frames.size());
  EXPECT_EQ(r.frames.size() + damaged, last - first + 1);
  // One search per damaged stretch, plus one for the garbage before the first frame.
  EXPECT_GE(src->decoder_stats().resyncs, runs);
  EXPECT_LE(src->decoder_stats().resyncs, runs + 1);
  EXPECT_GT(src->decoder_stats().crc_errors, 0U);
  EXPECT_GT(src->decoder_stats().bytes_skipped, 0U);
}

TEST(SerialSource, ReconnectsAfterTheDeviceComesBackAndCountsTheFramesLostMeanwhile) {
  test::ScratchDir dir("serial-reconnect");
  const auto link = (dir / "tty").string(), log = (dir / "log").string();
  McuSim sim({"--pty", link, "--rate", "400", "--frames", "1000", "--disconnect-after", "0.8", "--reconnect-after",
              "0.6", "--log", log, "--linger", "20"});
  ASSERT_TRUE(sim.wait_for("ready", std::chrono::seconds(10))) << sim.out();
  auto src = open_serial("serial:" + link + ",timeout_ms=5000,reconnect_s=5");
  ASSERT_NE(src, nullptr);
  const Received r = receive(*src, sim, log, std::chrono::seconds(9));
  ASSERT_TRUE(sim.done()) << sim.out();
  const SimLog sl = read_log(log);
  ASSERT_GE(sl.disconnect_seq, 0);
  EXPECT_GE(src->disconnects(), 1U);
  EXPECT_GE(src->reconnects(), 1U);
  ASSERT_FALSE(r.seqs.empty());
  const std::uint64_t first = *r.seqs.begin(), last = *r.seqs.rbegin();
  const auto disc = static_cast<std::uint64_t>(sl.disconnect_seq);
  // Frames still in the pty buffers when socat is killed die with it (a real unplug loses them too):
  // that loss is the tail of what was sent before the disconnect, never a hole in the middle.
  std::uint64_t offline = 0, in_flight = 0, last_before = 0;
  for (const auto s : r.seqs)
    if (s < disc) last_before = s;
  for (const auto& [s, fate] : sl.fate) {
    if (fate == "offline") {
      ++offline;
      EXPECT_FALSE(r.seqs.count(s)) << "frame " << s << " made while disconnected was received";
    } else if (fate == "sent" && s >= first && !r.seqs.count(s)) {
      EXPECT_LT(s, disc) << "frame " << s << " sent after the reconnect was not received";
      EXPECT_GT(s, last_before) << "frame " << s << " is a hole before frame " << last_before;
      ++in_flight;
    }
  }
  EXPECT_GT(offline, 100U);
  EXPECT_GT(last, disc);  // frames after the reconnect arrived
  EXPECT_EQ(src->stats().dropped_frames, offline + in_flight);
  EXPECT_EQ(src->stats().dropped_frames, last - first + 1 - r.frames.size());
  EXPECT_GE(src->stats().sequence_gaps, 1U);
}

TEST(SerialSource, DeviceThatVanishesAndDoesNotComeBackIsAClearError) {
  test::ScratchDir dir("serial-vanish");
  const auto link = (dir / "tty").string();
  McuSim sim({"--pty", link, "--rate", "200", "--frames", "4000", "--disconnect-after", "0.5", "--reconnect-after", "60"});
  ASSERT_TRUE(sim.wait_for("ready", std::chrono::seconds(10))) << sim.out();
  auto src = open_serial("serial:" + link + ",timeout_ms=5000,reconnect_s=0.5");
  ASSERT_NE(src, nullptr);
  const auto until = Clock::now() + std::chrono::seconds(8);
  Frame f;
  std::size_t frames = 0;
  const InputError e = test::catch_input([&] {
    while (Clock::now() < until)
      if (src->poll(f, std::chrono::milliseconds(50)) == PollStatus::frame) ++frames;
  });
  EXPECT_GT(frames, 20U);
  EXPECT_NE(e.file().find(link), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("vanished"), std::string::npos) << e.what();
}

TEST(SerialSource, PortThatDoesNotExistOrIsNotATerminal) {
  test::ScratchDir dir("serial-missing");
  const std::string missing = (dir / "ttyNONE").string();
  InputError e = test::catch_input([&] { io::open_source("serial:" + missing); });
  EXPECT_EQ(e.file(), "serial:" + missing);
  EXPECT_NE(e.message().find("no such serial port"), std::string::npos) << e.what();
  const auto plain = dir / "file";
  std::ofstream(plain) << "not a tty\n";
  e = test::catch_input([&] { io::open_source("serial:" + plain.string()); });
  EXPECT_NE(e.message().find("not a serial port"), std::string::npos) << e.what();
}

TEST(SerialSource, CliNamesTheMissingPortWithExit2) {
  test::ScratchDir dir("serial-cli");
  const std::string missing = (dir / "ttyUSB9").string();
  const auto r = test::run_memsnav("process serial:" + missing + " --out " + (dir / "out").string(), test::Streams::merged);
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("serial:" + missing), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no such serial port"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "trajectory.csv"));
}

TEST(SerialSource, PermissionDeniedNamesTheFix) {
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(grantpt(master), 0);
  ASSERT_EQ(unlockpt(master), 0);
  const std::string slave = ptsname(master);
  ASSERT_EQ(chmod(slave.c_str(), 0), 0);
  // root may open anything: the check runs as nobody.
  const int rc = test::run_unprivileged([&] {
    try {
      io::open_source("serial:" + slave);
    } catch (const InputError& err) {
      const std::string m = err.what();
      return m.find("permission denied") != std::string::npos && m.find(slave) != std::string::npos ? 0 : 1;
    }
    return 2;
  });
  close(master);
  EXPECT_EQ(rc, 0) << "1: other message, 2: opened, 125: could not drop privileges";
}

namespace {
// A pty whose master the test writes to; the slave is reached through a link (as socat's are).
struct TestPty {
  int master = -1;
  std::string link;
  explicit TestPty(const test::ScratchDir& dir) {
    master = posix_openpt(O_RDWR | O_NOCTTY);
    if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0) return;
    link = (dir / "tty").string();
    std::filesystem::create_symlink(ptsname(master), link);
  }
  ~TestPty() {
    if (master >= 0) close(master);
  }
};
}  // namespace

TEST(SerialSource, StreamThatNeverSyncsIsAClearError) {
  test::ScratchDir dir("serial-garbage");
  TestPty pty(dir);
  ASSERT_FALSE(pty.link.empty());
  std::atomic<bool> stop{false};
  std::thread writer([&] {  // line noise at a wrong baud rate: random bytes
    std::uint32_t x = 12345;
    while (!stop) {
      std::uint8_t b[64];
      for (auto& v : b) v = static_cast<std::uint8_t>((x = x * 1664525U + 1013904223U) >> 24);
      if (write(pty.master, b, sizeof b) < 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  const InputError e = test::catch_input([&] { io::open_source("serial:" + pty.link + ",timeout_ms=600"); });
  stop = true;
  writer.join();
  EXPECT_EQ(e.file(), "serial:" + pty.link);
  EXPECT_NE(e.message().find("no header frame within 600 ms"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("no valid frame"), std::string::npos) << e.what();
}

TEST(SerialSource, SilentDeviceIsAClearError) {
  test::ScratchDir dir("serial-silent");
  TestPty pty(dir);
  ASSERT_FALSE(pty.link.empty());
  const InputError e = test::catch_input([&] { io::open_source("serial:" + pty.link + ",timeout_ms=300,baud=9600"); });
  EXPECT_NE(e.message().find("no data at all"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("9600 baud"), std::string::npos) << e.what();
}

TEST(SerialSource, SpecKeysAreChecked) {
  EXPECT_EQ(io::parse_serial_spec("/dev/ttyACM0,baud=9600,reconnect_s=2.5").baud, 9600);
  EXPECT_DOUBLE_EQ(io::parse_serial_spec("/dev/ttyACM0,reconnect_s=2.5").reconnect_s, 2.5);
  EXPECT_EQ(test::catch_input([] { io::parse_serial_spec("/dev/ttyACM0,bud=9600"); }).field(), "bud");
  EXPECT_EQ(test::catch_input([] { io::parse_serial_spec("/dev/ttyACM0,baud=fast"); }).field(), "baud");
  EXPECT_EQ(test::catch_input([] { io::parse_serial_spec("/dev/ttyACM0,timeout_ms=0"); }).field(), "timeout_ms");
  EXPECT_EQ(test::catch_input([] { io::parse_serial_spec(",baud=9600"); }).field(), "port");
}

TEST(SerialSource, StreamThatLosesSyncForGoodIsAClearError) {
  test::ScratchDir dir("serial-lost-sync");
  TestPty pty(dir);
  ASSERT_FALSE(pty.link.empty());
  serial::DeviceHeader h;
  h.period_us = 10000;
  h.channels = {"acc_x_counts"};
  std::vector<std::uint8_t> hb;
  serial::encode_header(h, hb);
  serial::SampleRecord s;
  s.n = 1;
  s.counts[0] = 300;
  serial::encode_sample(s, false, hb);
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    // The same header and sample for 300 ms (bytes written before the slave is opened may be dropped;
    // the repeated sample is a duplicate and delivered once), then only noise (the device was switched
    // to another baud rate).
    const auto noise_from = Clock::now() + std::chrono::milliseconds(300);
    while (!stop && Clock::now() < noise_from) {
      if (write(pty.master, hb.data(), hb.size()) < 0) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::uint8_t b[32];
    std::uint32_t x = 7;
    while (!stop) {
      for (auto& v : b) v = static_cast<std::uint8_t>((x = x * 1664525U + 1013904223U) >> 24);
      if (write(pty.master, b, sizeof b) < 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  Frame f;
  std::size_t frames = 0;
  bool opened = false;
  const auto until = Clock::now() + std::chrono::seconds(8);
  const InputError e = test::catch_input([&] {
    auto src = open_serial("serial:" + pty.link + ",timeout_ms=400");
    opened = src != nullptr;
    while (src && Clock::now() < until)
      if (src->poll(f, std::chrono::milliseconds(50)) == PollStatus::frame) ++frames;
  });
  stop = true;
  writer.join();
  EXPECT_TRUE(opened) << e.what();
  EXPECT_EQ(frames, 1U);
  EXPECT_NE(e.message().find("no valid frame for 400 ms"), std::string::npos) << e.what();
}
