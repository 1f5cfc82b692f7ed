// Every input the fuzzer found a defect with (tests/io/fuzz_regressions/<target>/<name>), replayed through
// the same entry point as the fuzz target (fuzz/fuzz_targets.hpp), in the normal and the ASan builds.
// The file name says what the parser must make of it: "refused-*" an InputError naming the file,
// "accepted-*" a clean read. Any other exception fails the test; a crash or sanitizer report fails the run.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "../../fuzz/fuzz_targets.hpp"
#include "io_test_util.hpp"

using memsnav::test::kSourceDir;

namespace {

std::string read_all(const std::filesystem::path& p) {
  std::string bytes(std::filesystem::file_size(p), '\0');
  std::ifstream in(p, std::ios::binary);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  EXPECT_TRUE(in) << p;
  return bytes;
}

TEST(FuzzRegressions, EveryFoundInputIsRefusedOrReadAsNamed) {
  const auto root = kSourceDir / "tests/io/fuzz_regressions";
  const auto& targets = memsnav::fuzz::targets();
  std::size_t inputs = 0;
  for (const auto& dir : std::filesystem::directory_iterator(root)) {
    if (!dir.is_directory()) continue;
    const auto target = dir.path().filename().string();
    const auto it = targets.find(target);
    ASSERT_NE(it, targets.end()) << "no fuzz target named " << target << " (folder " << dir.path() << ")";
    std::set<std::filesystem::path> files;  // sorted: a stable order in the log
    for (const auto& f : std::filesystem::directory_iterator(dir.path())) files.insert(f.path());
    for (const auto& f : files) {
      const auto name = f.filename().string();
      const bool want_refused = name.starts_with("refused-");
      ASSERT_TRUE(want_refused || name.starts_with("accepted-")) << f << ": name must start with refused- or accepted-";
      SCOPED_TRACE(target + "/" + name);
      memsnav::fuzz::Outcome out;
      EXPECT_NO_THROW(out = it->second(read_all(f)));
      EXPECT_EQ(out.refused, want_refused) << out.what;
      ++inputs;
    }
  }
  EXPECT_GT(inputs, 0u);
  std::filesystem::remove_all(memsnav::fuzz::scratch_dir());
}

}  // namespace
