// An output that cannot be written is the user's environment, not a bug: InputError naming the path
// (exit 2 from the CLI), and nothing left behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "cli_run.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;

TEST(AtomicFile, MissingFolderIsAnInputErrorNamingThePath) {
  const memsnav::test::ScratchDir d("atomic-file");
  const fs::path target = d / "no-such-folder" / "out.csv";
  try {
    memsnav::io::AtomicFile f(target);
    FAIL() << "expected InputError";
  } catch (const memsnav::InputError& e) {
    EXPECT_EQ(e.file(), target.string());
    EXPECT_NE(std::string(e.what()).find("cannot create"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(d / "no-such-folder"));
}

TEST(AtomicFile, CliOutputIntoAMissingFolderExitsTwo) {
  const memsnav::test::ScratchDir d("atomic-file-cli");
  const fs::path target = d / "missing" / "tumble.csv";
  const auto r = memsnav::test::run_memsnav("calib simulate tumble --out '" + target.string() + "'");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find(target.string()), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(target));
}

TEST(AtomicFile, RenameNoReplaceNeverOverwrites) {
  const memsnav::test::ScratchDir d("atomic-rename");
  std::ofstream(d / "a") << "new";
  std::ofstream(d / "taken") << "old";
  EXPECT_FALSE(memsnav::io::rename_no_replace(d / "a", d / "taken"));
  std::ifstream t(d / "taken");
  std::string got;
  t >> got;
  EXPECT_EQ(got, "old");
  EXPECT_TRUE(fs::exists(d / "a"));
  EXPECT_TRUE(memsnav::io::rename_no_replace(d / "a", d / "b"));
  EXPECT_FALSE(fs::exists(d / "a"));
  EXPECT_TRUE(fs::exists(d / "b"));
  EXPECT_THROW(memsnav::io::rename_no_replace(d / "missing", d / "c"), std::system_error);
  EXPECT_NO_THROW(memsnav::io::fsync_file(d / "b"));
  EXPECT_NO_THROW(memsnav::io::fsync_parent_directory(d / "b"));
}
