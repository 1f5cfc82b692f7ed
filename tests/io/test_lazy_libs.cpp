// libmatio and libiio are opened when first needed (src/io/lazy_libs.cpp): a command that reads neither a
// .mat file nor an iio device does not load them nor the ~45 libraries they pull in (HDF5, libcurl,
// GnuTLS, libxml2, ...), and one that reads a MATLAB file loads libmatio then and works. The loader's
// own trace (glibc's LD_DEBUG=files) says which libraries a run of memsnav loaded.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using memsnav::test::run_memsnav;

namespace {
memsnav::test::CmdResult traced(const std::string& args) {
  memsnav::test::RunOptions o;
  o.streams = memsnav::test::Streams::separate;
  o.env = "LD_DEBUG=files";
  return run_memsnav(args, o);
}
// Whether `name` (a library's file name, or "memsnav") was loaded for memsnav, following what loaded it.
bool for_memsnav(const std::multimap<std::string, std::string>& requesters, const std::string& name,
                 std::set<std::string>& seen) {
  if (name == "memsnav") return true;
  if (!seen.insert(name).second) return false;
  const auto [b, e] = requesters.equal_range(name);
  for (auto it = b; it != e; ++it)
    if (for_memsnav(requesters, it->second, seen)) return true;
  return false;
}

// True when the trace shows `lib` (a name prefix, "libmatio.so") loaded for memsnav: needed by memsnav or
// by a library loaded for it, or dlopened by one of them. Under an emulator (qemu-user, the arm64 cross
// build) the host's loader traces the emulator's own libraries in the same output (qemu needs GnuTLS):
// those chains lead to the emulator, not to memsnav, and do not count.
bool loaded(const memsnav::test::CmdResult& r, const std::string& lib) {
  std::multimap<std::string, std::string> requesters;  // library file name -> base name of what loaded it
  std::istringstream in(r.err);
  const std::regex line(R"(file=(\S+) \[\d+\];\s+(?:needed by|dynamically loaded by) (\S+))");
  for (std::string l; std::getline(in, l);) {
    std::smatch m;
    if (std::regex_search(l, m, line)) requesters.emplace(m[1].str(), fs::path(m[2].str()).filename().string());
  }
  for (const auto& [name, by] : requesters) {
    std::set<std::string> seen;
    if (name.rfind(lib, 0) == 0 && for_memsnav(requesters, name, seen)) return true;
  }
  return false;
}
}  // namespace

TEST(LazyLibraries, AllanOnATextFileLoadsNeitherMatioNorIio) {
  const memsnav::test::ScratchDir d("lazy-libs");
  const fs::path txt = d / "one.txt";
  {
    std::ofstream f(txt);
    for (int i = 0; i < 2000; ++i) f << 0.001 * (i % 13) << '\n';
  }
  const auto r = traced("allan '" + txt.string() + "' --rate 100 --quiet");
  ASSERT_EQ(r.rc, 0) << r.err.substr(r.err.size() > 2000 ? r.err.size() - 2000 : 0);
  ASSERT_TRUE(loaded(r, "libc.so.6")) << "no loader trace: LD_DEBUG not honoured?";
  for (const char* lib : {"libmatio.so", "libhdf5", "libcurl.so", "libgnutls.so", "libiio.so", "libxml2.so"})
    EXPECT_FALSE(loaded(r, lib)) << lib << " loaded by a run that reads a text file";
}

TEST(LazyLibraries, AMatlabFileLoadsMatioWhenRead) {
  const fs::path mat = fs::path(MEMSNAV_SHARED_DATA_DIR) / "pyshoe-vicon" / "2017-11-22-11-22-03.mat";
  ASSERT_TRUE(fs::exists(mat)) << mat;
  const auto r = traced("allan '" + mat.string() + "' --channel gyro_z_radps --quiet --json");
  ASSERT_EQ(r.rc, 0) << r.err.substr(r.err.size() > 2000 ? r.err.size() - 2000 : 0);
  EXPECT_TRUE(loaded(r, "libmatio.so")) << "the .mat file was read without libmatio?";
  EXPECT_NE(r.out.find("\"adev\""), std::string::npos) << r.out.substr(0, 300);
  EXPECT_FALSE(loaded(r, "libiio.so"));
}
