// --taus all: the O(N log^2 N) overlapping ADEV against the direct formula at every m.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "memsnav/allan/allan.hpp"
#include "memsnav/sim/rng.hpp"

using namespace memsnav::allan;

TEST(AllanAllTaus, MatchesDirectFormulaEveryM) {
  // white FM + random-walk FM + a large bias: the cases where cancellation could bite.
  auto eng = memsnav::sim::make_engine(42, 0);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int variant = 0; variant < 3; ++variant) {
    const std::size_t n = 6000 + static_cast<std::size_t>(variant) * 777;
    std::vector<double> y(n);
    double b = 0.0;
    for (auto& v : y) {
      b += (variant == 2 ? 0.05 : 0.001) * g(eng);
      v = 4.5 + b + g(eng);
    }
    const auto x = rate_to_phase(y, 0.01);
    const auto all = oadev_all_taus(x, 0.01, variant == 0 ? 0 : 64);
    ASSERT_EQ(all.size(), all_factors(Kind::oadev, x.size()).size());
    double worst = 0.0;
    for (std::size_t m = 1; m <= all.size(); ++m) {
      const double d = *deviation_phase(x, 0.01, Kind::oadev, m);
      worst = std::max(worst, std::fabs(all[m - 1] / d - 1.0));
    }
    EXPECT_LT(worst, 1e-7) << "variant " << variant;
  }
}

TEST(AllanAllTaus, TinyRecords) {
  std::vector<double> x = {0.0, 1.0, 0.5, 2.0, 1.0};
  const auto all = oadev_all_taus(x, 1.0);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_NEAR(all[0], *deviation_phase(x, 1.0, Kind::oadev, 1), 1e-12);
  EXPECT_TRUE(oadev_all_taus(std::vector<double>{0.0, 1.0}, 1.0).empty());
}
