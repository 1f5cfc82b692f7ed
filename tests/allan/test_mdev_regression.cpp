// Modified kinds (mdev, tdev) on a short phase record with the CLI's far factor grid: the far strides
// receive batches with a P value but no B value yet, which once divided by a zero ring capacity (SIGFPE).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <utility>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "memsnav/allan/allan.hpp"

using namespace memsnav::allan;

namespace {

std::vector<double> random_walk_phase(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::vector<double> x(n);
  double v = 0.0;
  for (auto& xi : x) xi = v += nd(rng);
  return x;
}

}  // namespace

TEST(AllanMdevRegression, ShortPhaseRecordWithFarFactorsMatchesExact) {
  const auto x = random_walk_phase(1001, 3);
  for (Kind k : {Kind::mdev, Kind::tdev}) {
    for (std::size_t block : {std::size_t{1001}, std::size_t{1}, std::size_t{7}, std::size_t{500}}) {
      StreamOptions o;
      o.kind = k;
      o.factors = octave_factors(k, std::size_t{1} << 42);  // as the CLI asks: most have no term here
      StreamingAllan est(o);
      for (std::size_t i = 0; i < x.size(); i += block)
        est.push_phase(std::span<const double>(x.data() + i, std::min(block, x.size() - i)));
      const auto pts = est.results();
      ASSERT_FALSE(pts.empty()) << kind_name(k) << " block " << block;
      for (const auto& p : pts) {
        const auto ex = deviation_phase(x, 1.0, k, p.m);
        ASSERT_TRUE(ex.has_value()) << p.m;
        EXPECT_NEAR(p.dev / *ex, 1.0, 1e-9) << kind_name(k) << " m=" << p.m << " block " << block;
        EXPECT_EQ(p.n_terms, n_terms(k, x.size(), p.m));
      }
      EXPECT_FALSE(est.skipped().empty());  // the far factors are reported, not computed
    }
  }
}

TEST(AllanMdevRegression, StridedModifiedLevelsOnAShortRecord) {
  // A small exact limit puts factors above 4 on strides, each stride halving the last batch down to
  // a single P value without its B pair.
  const auto x = random_walk_phase(1001, 5);
  StreamOptions o;
  o.kind = Kind::mdev;
  o.factors = octave_factors(Kind::mdev, std::size_t{1} << 20);
  o.max_exact_m = 4;
  o.max_strided_r = 2;
  StreamingAllan est(o);
  est.push_phase(x);
  const auto pts = est.results();
  ASSERT_GE(pts.size(), 3u);
  for (const auto& p : pts) {
    EXPECT_TRUE(std::isfinite(p.dev)) << p.m;
    EXPECT_GT(p.dev, 0.0) << p.m;
  }
}

TEST(AllanMdevRegression, CliMdevOfStable32PhaseData) {
  const std::string file = std::string(MEMSNAV_SHARED_DATA_DIR) + "/allan-reference/phasedat/PHASE.DAT";
  ASSERT_TRUE(std::ifstream(file).good()) << file;
  const auto r = memsnav::test::run_memsnav("allan '" + file + "' --rate 1 --integrated --kind mdev --quiet --json",
                                            memsnav::test::Streams::stdout_only);
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(0, r.out.find('\n')));
  EXPECT_EQ(j["kind"], "mdev");
  // Stable32's modified sigma (phase_dat_mdev.txt, printed to 5 digits) at AF 1, 2, 4.
  const std::vector<std::pair<double, double>> want = {{1.0, 2.9223e-01}, {2.0, 1.5821e-01}, {4.0, 1.0780e-01}};
  const auto tau = j["tau_s"].get<std::vector<double>>();
  const auto dev = j["adev"].get<std::vector<double>>();
  ASSERT_EQ(tau.size(), dev.size());
  for (const auto& [t, d] : want) {
    bool found = false;
    for (std::size_t i = 0; i < tau.size(); ++i)
      if (std::abs(tau[i] - t) < 1e-9) {
        found = true;
        EXPECT_NEAR(dev[i] / d, 1.0, 1e-4) << "tau " << t;
      }
    EXPECT_TRUE(found) << "tau " << t << " missing";
  }
}
