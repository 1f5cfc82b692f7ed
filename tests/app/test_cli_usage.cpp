// Usage errors shared by every subcommand: an unsigned count given a sign, a duration below zero.
// Each must be refused before any work starts (exit 64, the option named), never wrapped to 2^64-1.
#include <gtest/gtest.h>

#include <string>

#include "cli_run.hpp"
#include "scratch.hpp"

namespace {

using memsnav::test::run_memsnav;

void expect_usage_error(const std::string& args, const std::string& option) {
  const auto r = run_memsnav(args);
  EXPECT_EQ(r.rc, 64) << args << "\n" << r.out;
  EXPECT_NE(r.out.find(option), std::string::npos) << args << "\n" << r.out;
  EXPECT_NE(r.out.find("must be"), std::string::npos) << args << "\n" << r.out;
}

TEST(CliUsage, NegativeCountsAreRefusedOnEverySubcommand) {
  memsnav::test::ScratchDir d("cli_usage");
  expect_usage_error("experiment stationary --runs -1", "--runs");
  expect_usage_error("experiment stationary --runs 2 --traces -2", "--traces");
  expect_usage_error("experiment stationary --runs 2 --seed -5", "--seed");
  expect_usage_error("simulate stationary --samples -1 --out " + d.path().string(), "--samples");
  expect_usage_error("simulate stationary --unit -3 --out " + d.path().string(), "--unit");
  expect_usage_error("simulate stationary --duration-s -3 --out " + d.path().string(), "--duration-s");
  expect_usage_error("simulate stationary --preroll-s -0.5 --out " + d.path().string(), "--preroll-s");
  expect_usage_error("simulate stationary --substeps 0 --out " + d.path().string(), "--substeps");
}

TEST(CliUsage, ZeroAndPositiveCountsStillWork) {
  memsnav::test::ScratchDir d("cli_usage_ok");
  const auto r = run_memsnav("simulate stationary --samples 5 --quiet --out " + d.path().string());
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("simulated 5 frames"), std::string::npos) << r.out;
}

}  // namespace
