// Permission denied on every kind of input and output the unit touches: an error that names the path,
// says "permission denied" and how to fix it where there is a usual fix, and leaves no partial output.
// The CI containers run as root, which may open anything, so each check runs as nobody
// (tests/support/unprivileged.hpp).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "iio_tree.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/controls.hpp"
#include "memsnav/io/sources.hpp"
#include "scratch.hpp"
#include "unprivileged.hpp"

namespace fs = std::filesystem;
using namespace memsnav;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// 0: f threw an InputError whose text has `path`, "permission denied" and `hint`; 1: another message;
// 2: f did not throw; 3: another exception.
template <class F>
int denied_with(F&& f, const std::string& path, const std::string& hint) {
  try {
    f();
  } catch (const InputError& e) {
    const std::string m = lower(e.what());
    return m.find(lower(path)) != std::string::npos && m.find("permission denied") != std::string::npos &&
                   m.find(lower(hint)) != std::string::npos
               ? 0
               : 1;
  } catch (...) {
    return 3;
  }
  return 2;
}

constexpr const char* kWhy = "0: ok, 1: other message, 2: no error, 3: other exception, 125: cannot drop root";

// A scratch folder that nobody may enter (its files' own modes decide).
struct OpenScratch {
  test::ScratchDir dir{"perm"};
  OpenScratch() { fs::permissions(dir.path(), fs::perms(0755)); }
};

fs::path unreadable_file(const OpenScratch& s, const std::string& name, const std::string& text) {
  const fs::path p = s.dir / name;
  std::ofstream(p) << text;
  fs::permissions(p, fs::perms::none);
  return p;
}

}  // namespace

TEST(PermissionDenied, RecordingFileNamesTheFile) {
  OpenScratch s;
  const fs::path f = unreadable_file(s, "walk.csv", "t_s,acc_x_mps2\n0,0\n");
  EXPECT_EQ(test::run_unprivileged([&] { return denied_with([&] { io::open_source(f.string()); }, f.string(), ""); }), 0)
      << kWhy;
}

TEST(PermissionDenied, IioDeviceNamesTheGroup) {
  test::FakeIioTree t;
  fs::permissions(t.dir.path(), fs::perms(0755));
  // The kernel's sysfs is world-readable; the character device is what a udev rule or group opens.
  for (const auto& e : fs::recursive_directory_iterator(t.dir.path()))
    fs::permissions(e.path(), e.is_directory() ? fs::perms(0755) : fs::perms(0644));
  fs::permissions(t.data, fs::perms::none);
  EXPECT_EQ(test::run_unprivileged([&] {
              return denied_with(
                  [&] {
                    auto src = io::open_source("iio:ads1015,channels=voltage0,rate=100,root=" + t.root());
                    Frame f;
                    src->next(f);
                  },
                  "iio:device0", "group iio");
            }),
            0)
      << kWhy;
}

TEST(PermissionDenied, I2cBusNamesTheGroup) {
  OpenScratch s;
  const fs::path bus = unreadable_file(s, "i2c-7", "");
  EXPECT_EQ(test::run_unprivileged([&] {
              return denied_with([&] { io::open_source("i2c:" + bus.string() + ":0x48"); }, bus.string(), "group i2c");
            }),
            0)
      << kWhy;
}

TEST(PermissionDenied, GpioChipNamesTheGroup) {
  OpenScratch s;
  const fs::path chip = unreadable_file(s, "gpiochip9", "");
  EXPECT_EQ(test::run_unprivileged([&] {
              return denied_with([&] { io::make_control_panel("gpio:" + chip.string() + ":start=17,stop=27"); },
                                 chip.string(), "group gpio");
            }),
            0)
      << kWhy;
}

// The run store's folder is not writable: the recorder refuses before reading anything (exit 2), names
// the run file, and leaves neither a run nor a temporary behind.
TEST(PermissionDenied, RunFolderNotWritableLeavesNoRun) {
  OpenScratch s;
  const fs::path runs = s.dir / "runs";
  fs::create_directories(runs);
  fs::permissions(runs, fs::perms(0555));
  const fs::path db = runs / "run.db";
  const fs::path out = s.dir / "out.txt";
  std::ofstream(out).close();
  fs::permissions(out, fs::perms(0666));
  const std::string cmd = "'" + std::string(MEMSNAV_EXE) + "' record --source sim:square --fast --duration 5 --out '" +
                          db.string() + "' > '" + out.string() + "' 2>&1";
  const int rc = test::run_unprivileged([&] { return WEXITSTATUS(std::system(cmd.c_str())); });
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  EXPECT_EQ(rc, 2) << text;
  EXPECT_NE(text.find(db.string()), std::string::npos) << text;
  EXPECT_NE(text.find("permission denied: the folder " + runs.string() + " is not writable"), std::string::npos) << text;
  EXPECT_TRUE(fs::is_empty(runs)) << "nothing left in the runs folder";
}
