// `memsnav user-add` through the built executable: a new user is added, an existing one is refused
// (the file unchanged: a second line for a name would make `memsnav serve` refuse the whole file)
// unless --replace, which changes only that user's password.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "memsnav/io/users.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using memsnav::test::run_memsnav;
using memsnav::test::Streams;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

memsnav::test::CmdResult user_add(const fs::path& users, const std::string& args, const fs::path& password_file) {
  return run_memsnav("user-add '" + users.string() + "' " + args + " --iterations 1000",
                     {Streams::merged, "", password_file.string()});
}

TEST(UserAddCli, ExistingNameIsRefusedUnlessReplace) {
  const memsnav::test::ScratchDir d("user-add-cli");
  const fs::path users = d / "users", pw1 = d / "pw1", pw2 = d / "pw2";
  std::ofstream(pw1) << "first-secret\n";
  std::ofstream(pw2) << "second-secret\n";
  std::ofstream(users) << "# command post logins\n";
  ASSERT_EQ(user_add(users, "chief", pw1).rc, 0);
  const auto added = user_add(users, "engine7", pw1);
  ASSERT_EQ(added.rc, 0) << added.out;
  EXPECT_NE(added.out.find("added user engine7"), std::string::npos) << added.out;
  ::chmod(users.c_str(), 0600);
  const std::string before = slurp(users);

  const auto again = user_add(users, "chief", pw2);
  EXPECT_EQ(again.rc, 64) << again.out;  // a usage error naming the option that would allow it
  EXPECT_NE(again.out.find("--replace"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("user 'chief' already exists"), std::string::npos) << again.out;
  EXPECT_EQ(slurp(users), before);  // untouched
  const auto still = memsnav::io::UsersFile::load(users);  // and still a valid users file
  EXPECT_EQ(still.size(), 2U);
  EXPECT_TRUE(still.check("chief", "first-secret"));

  const auto replaced = user_add(users, "chief --replace", pw2);
  ASSERT_EQ(replaced.rc, 0) << replaced.out;
  EXPECT_NE(replaced.out.find("replaced the password of user chief"), std::string::npos) << replaced.out;
  const auto after = memsnav::io::UsersFile::load(users);
  EXPECT_EQ(after.size(), 2U);
  EXPECT_TRUE(after.check("chief", "second-secret"));
  EXPECT_FALSE(after.check("chief", "first-secret"));
  EXPECT_TRUE(after.check("engine7", "first-secret"));  // the other user untouched
  const std::string text = slurp(users);
  EXPECT_EQ(text.rfind("# command post logins\nchief:", 0), 0U) << text;  // comment and order kept
  struct stat st {};
  ASSERT_EQ(::stat(users.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600U);  // the rewritten file keeps its permissions
  for (const auto& e : fs::directory_iterator(d.path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();

  // --replace for a name not there yet simply adds it.
  const auto fresh = user_add(users, "ladder3 --replace", pw1);
  ASSERT_EQ(fresh.rc, 0) << fresh.out;
  EXPECT_NE(fresh.out.find("added user ladder3"), std::string::npos) << fresh.out;
  EXPECT_EQ(memsnav::io::UsersFile::load(users).size(), 3U);
}

TEST(UserAddCli, BadNameEmptyPasswordAndBrokenFileAreRefused) {
  const memsnav::test::ScratchDir d("user-add-cli-bad");
  const fs::path users = d / "users", pw = d / "pw", empty = d / "empty";
  std::ofstream(pw) << "s3cret\n";
  std::ofstream(empty) << "\n";
  const auto name = user_add(users, "'a b'", pw);
  EXPECT_EQ(name.rc, 64) << name.out;
  EXPECT_NE(name.out.find("NAME"), std::string::npos) << name.out;
  const auto nopw = user_add(users, "chief", empty);
  EXPECT_EQ(nopw.rc, 64) << nopw.out;
  EXPECT_NE(nopw.out.find("empty password"), std::string::npos) << nopw.out;
  EXPECT_FALSE(fs::exists(users));
  std::ofstream(users) << "not a users line\n";
  const auto broken = user_add(users, "chief", pw);
  EXPECT_EQ(broken.rc, 2) << broken.out;
  EXPECT_EQ(slurp(users), "not a users line\n");
}

TEST(UserAddCli, WorkFactorSaltAndHashOutsideTheirBoundsAreRefusedNamingLineAndField) {
  // A mistyped iteration count of 2e9 would make every login of `memsnav serve` take about half an hour.
  const memsnav::test::ScratchDir d("user-add-cli-bounds");
  const fs::path pw = d / "pw";
  std::ofstream(pw) << "s3cret\n";
  const std::string salt16(32, 'a'), hash32(64, 'b');
  const struct {
    std::string line, field;
  } cases[] = {{"chief:pbkdf2-sha256:2000000000:" + salt16 + ":" + hash32, "iterations"},
               {"chief:pbkdf2-sha256:1000:abcd:" + hash32, "salt"},
               {"chief:pbkdf2-sha256:1000:" + salt16 + ":" + std::string(1000, 'c'), "hash"}};
  for (const auto& c : cases) {
    const fs::path users = d / ("users-" + c.field);
    std::ofstream(users) << "# command post\n" << c.line << "\n";
    const auto r = user_add(users, "crew", pw);
    EXPECT_EQ(r.rc, 2) << r.out;
    EXPECT_NE(r.out.find(users.string() + ":2"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(c.field), std::string::npos) << r.out;
    EXPECT_EQ(slurp(users), "# command post\n" + c.line + "\n");  // untouched
  }
  const fs::path fresh = d / "users-new";
  const auto big = run_memsnav("user-add '" + fresh.string() + "' crew --iterations 20000000",
                               {Streams::merged, "", pw.string()});
  EXPECT_EQ(big.rc, 64) << big.out;
  EXPECT_NE(big.out.find("--iterations"), std::string::npos) << big.out;
  EXPECT_FALSE(fs::exists(fresh));
}

}  // namespace
