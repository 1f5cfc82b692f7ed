// The run store under faults: a full disk or a removed card (an SQLite VFS shim, made the default VFS
// for the test, that fails every write after a byte budget), and kill -9 of a writing child process at
// seeded random moments. In both cases every sample reported committed must be readable afterwards.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "forked_child.hpp"
#include "io_test_util.hpp"
#include "memsnav/io/run_store.hpp"
#include "memsnav/io/sources.hpp"

namespace memsnav::io {
namespace {

namespace fs = std::filesystem;

fs::path fresh_fault_run(const std::string& name) { return test::fresh_run_path("runstore-faults", name); }
using test::six_counts;

Frame frame(std::uint64_t i) {
  Frame f;
  f.t_ns = static_cast<std::int64_t>(i) * 100'000;  // 10 kHz
  f.seq = i;
  for (std::size_t c = 0; c < 6; ++c) f.value[c] = static_cast<double>((i * 13 + c * 97) % 1024);
  return f;
}

RecordingInfo fault_info() {
  RecordingInfo r;
  r.profile = "testbed-2007";
  r.rate_hz = 10000.0;
  r.device = "test";
  return r;
}

// Every frame i < n reads back exactly as written.
void expect_prefix_readable(const fs::path& p, std::uint64_t n) {
  auto src = open_source("rundb:" + p.string());
  Frame f;
  std::uint64_t i = 0;
  while (src->next(f)) {
    const Frame want = frame(i);
    ASSERT_EQ(f.t_ns, want.t_ns) << i;
    for (std::size_t c = 0; c < 6; ++c) ASSERT_EQ(f.value[c], want.value[c]) << i;
    ++i;
  }
  EXPECT_GE(i, n);
}

// --- the failing VFS ------------------------------------------------------------------------------------

struct ShimFile {
  sqlite3_file base;
  sqlite3_file* real;  // the default VFS's file, allocated right after this struct
};

std::atomic<std::int64_t> g_budget{0};  // bytes that may still be written
std::atomic<int> g_fail_code{SQLITE_FULL};
sqlite3_vfs* g_real = nullptr;

ShimFile* shim(sqlite3_file* f) { return reinterpret_cast<ShimFile*>(f); }
sqlite3_file* real(sqlite3_file* f) { return shim(f)->real; }

int x_close(sqlite3_file* f) { return real(f)->pMethods->xClose(real(f)); }
int x_read(sqlite3_file* f, void* b, int n, sqlite3_int64 o) { return real(f)->pMethods->xRead(real(f), b, n, o); }
int x_write(sqlite3_file* f, const void* b, int n, sqlite3_int64 o) {
  if (g_budget.fetch_sub(n) < n) return g_fail_code.load();
  return real(f)->pMethods->xWrite(real(f), b, n, o);
}
int x_truncate(sqlite3_file* f, sqlite3_int64 s) { return real(f)->pMethods->xTruncate(real(f), s); }
int x_sync(sqlite3_file* f, int fl) { return real(f)->pMethods->xSync(real(f), fl); }
int x_size(sqlite3_file* f, sqlite3_int64* s) { return real(f)->pMethods->xFileSize(real(f), s); }
int x_lock(sqlite3_file* f, int l) { return real(f)->pMethods->xLock(real(f), l); }
int x_unlock(sqlite3_file* f, int l) { return real(f)->pMethods->xUnlock(real(f), l); }
int x_reserved(sqlite3_file* f, int* r) { return real(f)->pMethods->xCheckReservedLock(real(f), r); }
int x_control(sqlite3_file* f, int op, void* a) { return real(f)->pMethods->xFileControl(real(f), op, a); }
int x_sector(sqlite3_file* f) { return real(f)->pMethods->xSectorSize(real(f)); }
int x_device(sqlite3_file* f) { return real(f)->pMethods->xDeviceCharacteristics(real(f)); }
int x_shm_map(sqlite3_file* f, int p, int s, int e, void volatile** m) { return real(f)->pMethods->xShmMap(real(f), p, s, e, m); }
int x_shm_lock(sqlite3_file* f, int o, int n, int fl) { return real(f)->pMethods->xShmLock(real(f), o, n, fl); }
void x_shm_barrier(sqlite3_file* f) { real(f)->pMethods->xShmBarrier(real(f)); }
int x_shm_unmap(sqlite3_file* f, int d) { return real(f)->pMethods->xShmUnmap(real(f), d); }

const sqlite3_io_methods kShimMethods = {2,           x_close,    x_read,    x_write,      x_truncate,   x_sync,
                                         x_size,      x_lock,     x_unlock,  x_reserved,   x_control,    x_sector,
                                         x_device,    x_shm_map,  x_shm_lock, x_shm_barrier, x_shm_unmap, nullptr,
                                         nullptr};

int x_open(sqlite3_vfs*, sqlite3_filename name, sqlite3_file* f, int flags, int* out) {
  auto* s = shim(f);
  s->real = reinterpret_cast<sqlite3_file*>(s + 1);
  const int rc = g_real->xOpen(g_real, name, s->real, flags, out);
  f->pMethods = rc == SQLITE_OK && s->real->pMethods ? &kShimMethods : nullptr;
  return rc;
}

sqlite3_vfs g_shim_vfs;

// Installs the shim as the default VFS for the life of the object.
struct FailingDisk {
  FailingDisk(std::int64_t budget, int code) {
    g_real = sqlite3_vfs_find(nullptr);
    g_shim_vfs = *g_real;
    g_shim_vfs.zName = "memsnav-failing-disk";
    g_shim_vfs.szOsFile = static_cast<int>(sizeof(ShimFile)) + g_real->szOsFile;
    g_shim_vfs.xOpen = x_open;
    g_shim_vfs.pNext = nullptr;
    g_budget = budget;
    g_fail_code = code;
    sqlite3_vfs_register(&g_shim_vfs, 1);
  }
  ~FailingDisk() {
    sqlite3_vfs_unregister(&g_shim_vfs);
    sqlite3_vfs_register(g_real, 1);
  }
  void heal() { g_budget = std::int64_t{1} << 60; }
};

void full_disk_case(int code, const std::string& hint) {
  const auto p = fresh_fault_run("full-" + std::to_string(code) + ".db");
  std::uint64_t reported = 0;
  std::string error;
  std::uint64_t written = 0;
  {
    FailingDisk disk(600'000, code);
    RunStoreOptions o;
    o.on_commit = [&](std::uint64_t n) { reported = n; };
    RunStoreWriter w(p, o);
    w.open(six_counts(), fault_info());
    try {
      for (std::uint64_t i = 0; i < 1'000'000; ++i, ++written) w.write(frame(i));
    } catch (const std::runtime_error& e) {
      error = e.what();
    }
    EXPECT_THROW(w.write(frame(written + 1)), std::runtime_error);  // the writer stays failed
    disk.heal();
  }
  ASSERT_FALSE(error.empty()) << "no write failure";
  EXPECT_NE(error.find(p.string()), std::string::npos) << error;
  EXPECT_NE(error.find(hint), std::string::npos) << error;
  EXPECT_GT(reported, 1000U);   // some transactions went through before the disk filled
  EXPECT_LT(reported, written);  // and the one in flight was lost, not more
  const auto s = verify_run(p);
  ASSERT_TRUE(s.ok) << s.problem;
  EXPECT_FALSE(s.complete);
  EXPECT_EQ(s.samples, reported);
  expect_prefix_readable(p, reported);
}

TEST(RunStoreFaults, FullDiskGivesClearErrorAndKeepsCommittedSamples) { full_disk_case(SQLITE_FULL, "disk is full"); }

TEST(RunStoreFaults, RemovedCardGivesClearErrorAndKeepsCommittedSamples) {
  full_disk_case(SQLITE_IOERR_WRITE, "card");
}

// The real unix VFS against a real write error: a child whose file size limit (RLIMIT_FSIZE, SIGXFSZ
// ignored) makes write(2) fail with EFBIG once the run reaches 400 kB, as a full card would.
TEST(RunStoreFaults, FileSizeLimitInAChildGivesClearErrorAndKeepsCommittedSamples) {
  const auto p = fresh_fault_run("fsize.db");
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{400'000, 400'000};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    std::uint64_t reported = 0;
    std::string msg = "no error";
    try {
      RunStoreOptions o;
      o.on_commit = [&](std::uint64_t n) { reported = n; };
      RunStoreWriter w(p, o);
      w.open(six_counts(), fault_info());
      for (std::uint64_t i = 0; i < 1'000'000; ++i) w.write(frame(i));
    } catch (const std::runtime_error& e) {
      msg = e.what();
    }
    const std::string out = std::to_string(reported) + "\n" + msg;
    if (::write(fds[1], out.data(), out.size()) < 0) _exit(3);
    _exit(0);
  }
  ::close(fds[1]);
  std::string got;
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) got.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const auto nl = got.find('\n');
  ASSERT_NE(nl, std::string::npos) << got;
  const std::uint64_t reported = std::stoull(got.substr(0, nl));
  const std::string msg = got.substr(nl + 1);
  EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("SQLite"), std::string::npos) << msg;
  EXPECT_GT(reported, 1000U) << msg;
  const auto s = verify_run(p);
  ASSERT_TRUE(s.ok) << s.problem;
  EXPECT_FALSE(s.complete);
  EXPECT_EQ(s.samples, reported);
  expect_prefix_readable(p, reported);
}

// --- kill -9 -------------------------------------------------------------------------------------------

// Child: writes frames forever, printing "open" then each committed total to the pipe.
[[noreturn]] void child_writer(const fs::path& p, int fd) {
  auto say = [fd](const std::string& s) {
    const std::string line = s + "\n";
    if (::write(fd, line.data(), line.size()) < 0) _exit(3);
  };
  try {
    RunStoreOptions o;
    o.on_commit = [&](std::uint64_t n) { say(std::to_string(n)); };
    RunStoreWriter w(p, o);
    w.open(six_counts(), fault_info());
    say("open");
    for (std::uint64_t i = 0;; ++i) w.write(frame(i));
  } catch (...) {
    _exit(4);
  }
}

TEST(RunStoreFaults, KillNineAtRandomMomentsLosesNothingCommitted) {
  std::mt19937_64 rng(20261218);
  std::uniform_int_distribution<int> delay_ms(1, 250);
  std::uint64_t max_reported = 0;
  // Six trials here (< 3 s); MEMSNAV_RUN_STORE_KILL_TRIALS=N runs more (a longer local soak).
  const char* env = std::getenv("MEMSNAV_RUN_STORE_KILL_TRIALS");
  const int trials = env ? std::max(1, std::atoi(env)) : 6;
  for (int trial = 0; trial < trials; ++trial) {
    const auto p = fresh_fault_run("kill-" + std::to_string(trial) + ".db");
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(fds[0]);
      child_writer(p, fds[1]);
    }
    ::close(fds[1]);
    std::string got;
    char buf[4096];
    while (got.find("open\n") == std::string::npos) {  // the run exists before the clock starts
      const ssize_t n = ::read(fds[0], buf, sizeof buf);
      ASSERT_GT(n, 0) << "child died before opening the run";
      got.append(buf, static_cast<std::size_t>(n));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status)) << "child exited with " << WEXITSTATUS(status);
    for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) got.append(buf, static_cast<std::size_t>(n));
    ::close(fds[0]);
    std::uint64_t reported = 0;
    std::size_t pos = got.find("open\n") + 5;
    for (std::size_t nl; (nl = got.find('\n', pos)) != std::string::npos; pos = nl + 1)
      reported = std::stoull(got.substr(pos, nl - pos));
    const auto s = verify_run(p);
    ASSERT_TRUE(s.ok) << "trial " << trial << ": " << s.problem;
    EXPECT_FALSE(s.complete);
    EXPECT_GE(s.samples, reported) << "trial " << trial;
    // At most the transaction committed just before the kill, not yet reported, is beyond it.
    EXPECT_LE(s.samples - reported, 1001U) << "trial " << trial;
    expect_prefix_readable(p, reported);
    max_reported = std::max(max_reported, reported);
  }
  EXPECT_GT(max_reported, 0U);  // the kills fell while commits were going on
}

// --- kill -9 while a run is being created -------------------------------------------------------------------

void remove_files(const fs::path& p) {
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(p.string() + suffix);
}

bool is_creation_temp(const fs::path& p) { return p.filename().string().find(".db.creating-") != std::string::npos; }

// Child: creates run-0.db, run-1.db, ... in `dir` as fast as it can (open, one frame, close), so that a
// kill at a random moment falls into a creation most of the time.
void create_runs_forever(const fs::path& dir) {
  for (std::uint64_t i = 0;; ++i) {
    RunStoreWriter w(dir / ("run-" + std::to_string(i) + ".db"));
    w.open(six_counts(), fault_info());
    w.write(frame(0));
    w.close();
  }
}

TEST(RunStoreFaults, KillNineWhileCreatingLeavesNoRunOrAValidOne) {
  // One run's creation timed here first, so that the kills spread over a few creations on any disk.
  const fs::path probe = test::io_tmp_dir() / "runstore-create-kill" / "probe.db";
  fs::create_directories(probe.parent_path());
  remove_files(probe);
  const auto t0 = std::chrono::steady_clock::now();
  {
    RunStoreWriter w(probe);
    w.open(six_counts(), fault_info());
    w.write(frame(0));
    w.close();
  }
  const auto one_us = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0).count();
  std::mt19937_64 rng(20261219);
  std::uniform_int_distribution<std::int64_t> delay_us(0, 4 * std::max<std::int64_t>(one_us, 1000));
  // 12 trials here (a few seconds: a creation fsyncs several times); MEMSNAV_RUN_STORE_CREATE_KILL_TRIALS=N
  // runs more.
  const char* env = std::getenv("MEMSNAV_RUN_STORE_CREATE_KILL_TRIALS");
  const int trials = env ? std::max(1, std::atoi(env)) : 12;
  int killed_before_rename = 0, runs = 0;
  for (int trial = 0; trial < trials; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const fs::path dir = test::io_tmp_dir() / "runstore-create-kill" / std::to_string(trial);
    fs::remove_all(dir);
    fs::create_directories(dir);
    {
      // Forked with no thread running in the test (ForkedChild): the child only touches SQLite.
      test::ForkedChild child([&] { create_runs_forever(dir); });
      child.go();
      std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    }  // SIGKILL and reap
    std::vector<fs::path> temps;
    for (const auto& e : fs::directory_iterator(dir)) {
      const auto& p = e.path();
      if (is_creation_temp(p)) {
        temps.push_back(p);
        continue;
      }
      if (p.extension() != ".db") continue;  // run-N.db-wal and -shm belong to the run beside them
      ++runs;
      const auto s = verify_run(p);
      EXPECT_TRUE(s.ok) << p << ": " << s.problem;
      EXPECT_LE(s.samples, 1U) << p;
      EXPECT_EQ(s.complete, s.samples == 1) << p;  // complete only with its frame
    }
    if (temps.empty()) continue;
    ++killed_before_rename;
    // A leftover of a dead process is removed by the next creation of that run name, and that run is sound.
    const std::string name = temps.front().filename().string();
    const fs::path run = dir / name.substr(0, name.find(".creating-"));
    EXPECT_FALSE(fs::exists(run)) << run << " exists beside its temporary";
    {
      RunStoreWriter w(run);
      w.open(six_counts(), fault_info());
      w.write(frame(0));
      w.close();
    }
    EXPECT_TRUE(verify_run(run).ok);
    for (const auto& e : fs::directory_iterator(dir)) EXPECT_FALSE(is_creation_temp(e.path())) << e.path() << " left";
  }
  std::printf("[ create   ] %d trials (one run takes %lld us), %d runs checked, %d kills before the rename\n", trials,
              static_cast<long long>(one_us), runs, killed_before_rename);
  EXPECT_GT(runs, 0);                  // the child did create runs ...
  EXPECT_GT(killed_before_rename, 0);  // ... and some kills fell inside a creation
}

TEST(RunStoreFaults, LeftoverTemporariesOfDeadProcessesGoAndOthersStay) {
  const fs::path dir = test::io_tmp_dir() / "runstore-leftovers";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const pid_t dead = ::fork();  // a pid that no longer exists once reaped
  ASSERT_GE(dead, 0);
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const std::string d = std::to_string(dead);
  for (const std::string& n : std::vector<std::string>{"r.db.creating-" + d + ".0", "r.db.creating-" + d + ".0-wal", "r.db.creating-" + d + ".3-journal",
                              "r.db.creating-1.0", "other.db.creating-" + d + ".0", "r.db.creating-x.0"})
    std::ofstream(dir / n) << "left by a kill";
  RunStoreWriter w(dir / "r.db");
  w.open(six_counts(), fault_info());
  w.write(frame(0));
  w.close();
  EXPECT_TRUE(verify_run(dir / "r.db").ok);
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  // pid 1 is alive; another run's leftovers and names not of the pattern are not this writer's business.
  EXPECT_EQ(left, (std::vector<std::string>{"other.db.creating-" + d + ".0", "r.db", "r.db.creating-1.0", "r.db.creating-x.0"}));
}

}  // namespace
}  // namespace memsnav::io
