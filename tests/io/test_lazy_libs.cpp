// libmatio and libiio are opened when first needed (src/io/lazy_libs.cpp): a command that reads neither a
// .mat file nor an iio device does not load them nor the ~45 libraries they pull in (HDF5, libcurl,
// GnuTLS, libxml2, ...), and one that reads a MATLAB file loads libmatio then and works. The loader's
// own trace (glibc's LD_DEBUG=files) says which libraries a run of memsnav loaded.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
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
bool loaded(const memsnav::test::CmdResult& r, const std::string& lib) {
  return r.err.find("file=" + lib) != std::string::npos;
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
