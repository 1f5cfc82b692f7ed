// kill -9 crash test of `memsnav record` (issue 10 section 3): the recorder runs as a child process on
// a simulated source, its `committed N` lines are read as they come, and it is SIGKILLed at a seeded
// random moment. Afterwards the run must open, pass verify_run, hold at least the N samples last
// reported committed (and exactly the simulator's frames for them), and be marked incomplete.
// MEMSNAV_CRASH_TRIALS / MEMSNAV_CRASH_SEED change the number of trials and the seed
// (scripts/soak-record.sh runs hundreds). Clean stops by SIGINT / SIGTERM are checked here too.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "memsnav/core/source.hpp"
#include "memsnav/io/run_store.hpp"
#include "memsnav/io/sources.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using namespace memsnav;

namespace {

// The recording every trial makes: the simulator flat out at 400 Hz for far longer than a trial lasts
// (ideal clock and sensors, ADC quantisation on: the counts are integers as the run store requires).
constexpr const char* kSource = "sim:stationary,duration_s=3600,errors=none,enable=adc_quantisation";
constexpr const char* kRate = "400";

std::uint64_t env_or(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtoull(v, nullptr, 10) : fallback;
}

// A child `memsnav record` whose stdout is read line by line.
class Recorder {
 public:
  explicit Recorder(const std::vector<std::string>& args) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], STDOUT_FILENO);
      const int devnull = ::open("/dev/null", O_WRONLY);
      ::dup2(devnull, STDERR_FILENO);
      ::close(fds[0]);
      ::close(fds[1]);
      std::vector<char*> argv;
      std::string exe = MEMSNAV_EXE;
      argv.push_back(exe.data());
      std::vector<std::string> copy = args;
      for (auto& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(exe.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    fd_ = fds[0];
  }
  ~Recorder() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      wait();
    }
    if (fd_ >= 0) ::close(fd_);
  }
  // Reads whatever stdout has until `deadline`; false once stdout is closed.
  bool read_until(std::chrono::steady_clock::time_point deadline) {
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return true;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      if (!read_some()) return false;
    }
  }
  // Everything left on the pipe (after the child died), then end of file.
  void drain() {
    while (read_some()) {
    }
  }
  void signal(int sig) const { ::kill(pid_, sig); }
  int wait() {
    int st = 0;
    if (pid_ > 0) ::waitpid(pid_, &st, 0);
    pid_ = -1;
    return st;
  }
  std::optional<std::uint64_t> last_committed() const { return last_; }
  std::uint64_t commit_lines() const { return lines_; }
  const std::string& bad_line() const { return bad_; }

 private:
  bool read_some() {
    char buf[4096];
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n <= 0) return false;
    pending_.append(buf, static_cast<std::size_t>(n));
    for (std::size_t nl; (nl = pending_.find('\n')) != std::string::npos;) {
      const std::string line = pending_.substr(0, nl);
      pending_.erase(0, nl + 1);
      if (line.rfind("committed ", 0) != 0) continue;  // the summary after a clean stop
      const std::uint64_t v = std::stoull(line.substr(10));
      if (last_ && v < *last_) bad_ = "committed count went down: " + line;
      last_ = v;
      ++lines_;
    }
    return true;
  }
  pid_t pid_ = -1;
  int fd_ = -1;
  std::string pending_;
  std::optional<std::uint64_t> last_;
  std::uint64_t lines_ = 0;
  std::string bad_;
};

std::vector<std::string> record_args(const fs::path& db) {
  return {"record", "--source", kSource, "--out", db.string(), "--fast", "--rate", kRate, "--method", "none"};
}

// The frames the recorder wrote must be the simulator's, in order, up to `n`.
void expect_sim_frames(const fs::path& db, std::uint64_t n) {
  io::SourceOptions so;
  so.rate_hz = std::stod(kRate);
  auto sim = io::open_source(kSource, so);
  auto run = io::open_run_source(db);
  Frame a, b;
  for (std::uint64_t i = 0; i < n; ++i) {
    ASSERT_TRUE(sim->next(a));
    ASSERT_TRUE(run->next(b)) << "run ends at sample " << i << " of " << n << " committed";
    ASSERT_EQ(a.t_ns, b.t_ns) << i;
    for (std::size_t c = 0; c < sim->layout().size(); ++c) ASSERT_EQ(a.value[c], b.value[c]) << i << " ch " << c;
  }
}

}  // namespace

TEST(RecordCrash, KillNineAtRandomMomentsLosesNothingCommitted) {
  const std::uint64_t trials = env_or("MEMSNAV_CRASH_TRIALS", 20);
  const std::uint64_t seed = env_or("MEMSNAV_CRASH_SEED", 1);
  std::mt19937_64 rng(seed);
  // Every 5th trial dies 0-100 ms after the spawn (start-up, creating the run, the first commits); the
  // others 0-250 ms after the first `committed` line, in the middle of the recording.
  std::uniform_int_distribution<int> early_ms(0, 100), delay_ms(0, 250);
  test::ScratchDir tmp("record-crash");
  std::uint64_t with_commits = 0, killed_while_creating = 0;
  for (std::uint64_t trial = 0; trial < trials; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial) + " seed " + std::to_string(seed));
    const fs::path db = tmp / ("run-" + std::to_string(trial) + ".db");
    const bool early = trial % 5 == 0;
    const int ms = early ? early_ms(rng) : delay_ms(rng);
    std::optional<std::uint64_t> committed;
    {
      Recorder rec(record_args(db));
      auto t0 = std::chrono::steady_clock::now();
      if (!early) {
        const auto limit = t0 + std::chrono::seconds(10);
        while (!rec.last_committed() && std::chrono::steady_clock::now() < limit)
          ASSERT_TRUE(rec.read_until(std::chrono::steady_clock::now() + std::chrono::milliseconds(5)))
              << "recorder ended by itself";
        ASSERT_TRUE(rec.last_committed().has_value()) << "no commit within 10 s";
        t0 = std::chrono::steady_clock::now();
      }
      ASSERT_TRUE(rec.read_until(t0 + std::chrono::milliseconds(ms))) << "recorder ended by itself";
      rec.signal(SIGKILL);
      const int st = rec.wait();
      rec.drain();  // lines printed before the kill still count as reported
      ASSERT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL) << "status " << st;
      EXPECT_EQ(rec.bad_line(), "");
      committed = rec.last_committed();
    }
    if (!fs::exists(db)) {
      // Killed before the run was renamed into place (docs/run-store.md, "Creating a run"): nothing was
      // promised, and no file that is not a run may be left under its name; at most the temporary.
      EXPECT_FALSE(committed.has_value());
      for (const auto& e : fs::directory_iterator(tmp.path()))
        if (e.path().filename().string().rfind(db.filename().string() + ".creating-", 0) == 0) {
          ++killed_while_creating;
          break;
        }
      continue;
    }
    // From its first moment under its name the run is sound, even when killed before `committed 0`.
    const io::RunSummary s = io::verify_run(db);
    ASSERT_TRUE(s.ok) << s.problem;
    EXPECT_FALSE(s.complete);
    const std::uint64_t n = committed.value_or(0);
    EXPECT_GE(s.samples, n);
    if (n > 0) {
      ++with_commits;
      expect_sim_frames(db, n);
    }
  }
  // Most trials die mid-recording, not before it began.
  EXPECT_GE(with_commits, trials / 2);
  std::printf("[ crash    ] %llu trials: %llu killed after a commit, %llu while creating the run\n",
              static_cast<unsigned long long>(trials), static_cast<unsigned long long>(with_commits),
              static_cast<unsigned long long>(killed_while_creating));
}

TEST(RecordCrash, SigintAndSigtermStopCleanlyAndCompleteTheRun) {
  test::ScratchDir tmp("record-stop");
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig == SIGINT ? "SIGINT" : "SIGTERM");
    const fs::path db = tmp / ("run-" + std::to_string(sig) + ".db");
    Recorder rec(record_args(db));
    const auto t0 = std::chrono::steady_clock::now();
    while (!rec.last_committed() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5))
      ASSERT_TRUE(rec.read_until(std::chrono::steady_clock::now() + std::chrono::milliseconds(20)));
    ASSERT_TRUE(rec.last_committed().has_value()) << "no commit within 5 s";
    rec.signal(sig);
    ASSERT_TRUE(rec.read_until(std::chrono::steady_clock::now() + std::chrono::seconds(10)) == false)
        << "recorder did not exit within 10 s of the signal";
    const int st = rec.wait();
    ASSERT_TRUE(WIFEXITED(st)) << st;
    EXPECT_EQ(WEXITSTATUS(st), 0);
    const io::RunSummary s = io::verify_run(db);
    ASSERT_TRUE(s.ok) << s.problem;
    EXPECT_TRUE(s.complete);
    EXPECT_EQ(s.samples, *rec.last_committed());  // the last line printed is the final commit
    EXPECT_FALSE(s.timing_json.empty());
    EXPECT_GE(s.events, 2U);  // start, stop
  }
}

// A signal is not the stop button: the stop event and the run flow's Stop transition say "stop requested".
TEST(RecordCrash, SigtermIsStoredAsStopRequestedInTheStopEventAndTransition) {
  test::ScratchDir tmp("record-stop-reason");
  const fs::path db = tmp / "run.db";
  Recorder rec({"record", "--source", kSource, "--out", db.string(), "--fast", "--rate", kRate, "--points", "5"});
  const auto t0 = std::chrono::steady_clock::now();
  // Well past the two calibrations of 5 points: gathering.
  while (rec.last_committed().value_or(0) < 200 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10))
    ASSERT_TRUE(rec.read_until(std::chrono::steady_clock::now() + std::chrono::milliseconds(20)));
  ASSERT_GE(rec.last_committed().value_or(0), 200U);
  rec.signal(SIGTERM);
  ASSERT_FALSE(rec.read_until(std::chrono::steady_clock::now() + std::chrono::seconds(10)));
  const int st = rec.wait();
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << st;
  std::string stop_reason, transition_reason;
  for (const auto& e : io::read_run_events(db)) {
    const auto d = nlohmann::json::parse(e.detail_json);
    if (e.kind == "stop") stop_reason = d.value("reason", "");
    if (e.kind == "state" && d.value("event", "") == "stop") transition_reason = d.value("reason", "");
  }
  EXPECT_EQ(stop_reason, "stop requested");
  EXPECT_EQ(transition_reason, "stop requested");
}

TEST(RecordCrash, SecondSigintAbortsButKeepsWhatWasCommitted) {
  test::ScratchDir tmp("record-abort");
  const fs::path db = tmp / "run.db";
  // Paced (no --fast): the recorder is waiting for the simulator's clock when the signals come.
  Recorder rec({"record", "--source", kSource, "--out", db.string(), "--rate", kRate, "--method", "none"});
  const auto t0 = std::chrono::steady_clock::now();
  while (!rec.last_committed() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5))
    ASSERT_TRUE(rec.read_until(std::chrono::steady_clock::now() + std::chrono::milliseconds(20)));
  ASSERT_TRUE(rec.last_committed().has_value());
  // Two different signals, so that both are pending at once (two SIGINTs sent back to back can merge
  // into one delivery); the handler counts each as a stop request.
  rec.signal(SIGINT);
  rec.signal(SIGTERM);
  rec.read_until(std::chrono::steady_clock::now() + std::chrono::seconds(10));
  const int st = rec.wait();
  rec.drain();
  ASSERT_TRUE(WIFEXITED(st)) << st;
  const io::RunSummary s = io::verify_run(db);
  ASSERT_TRUE(s.ok) << s.problem;
  EXPECT_GE(s.samples, *rec.last_committed());
  EXPECT_EQ(WEXITSTATUS(st), 130);
  EXPECT_FALSE(s.complete);
}
