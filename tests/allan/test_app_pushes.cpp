// app::allan hands the estimator the rows in pushes cut at every 65 536th row of the file and at every
// time gap, whatever the size of its reads and whether a reading thread runs ahead: the cuts fix the
// grouping of the estimator's sums, so the deviations are bit for bit those of pushing the record by
// hand that way. Here the reads (4096 rows), the clock probe (20 000 rows) and the pushes do not line
// up, and gaps fall on a push boundary, inside a push, back to back, and in the probe.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "memsnav/allan/allan.hpp"
#include "memsnav/app/allan.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using namespace memsnav;

namespace {

struct Record {
  std::vector<double> y;
  std::vector<std::size_t> gap_rows;  // rows preceded by a time gap
};

// A rate channel at 100 Hz with 1 s gaps before the given rows, written with 17 significant digits so
// that the values read back are the doubles written.
Record write_record(const fs::path& p, std::size_t n, const std::vector<std::size_t>& gap_rows) {
  Record r;
  r.gap_rows = gap_rows;
  std::mt19937_64 eng(11);
  std::normal_distribution<double> g(0.0, 0.02);
  std::ofstream f(p);
  f << "t_s,gyro_z_dps\n";
  double offset = 0.0;
  char buf[96];
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t gr : gap_rows)
      if (gr == i) offset += 1.0;
    const double y = 0.3 + g(eng) + 1e-7 * static_cast<double>(i);  // a slow drift: long taus are not flat
    r.y.push_back(y);
    std::snprintf(buf, sizeof buf, "%.6f,%.17g\n", static_cast<double>(i) * 0.01 + offset, y);
    f << buf;
  }
  return r;
}

// The estimator fed by hand: pushes cut at multiples of 65 536 rows and at the gaps.
std::vector<allan::TauPoint> by_hand(const Record& r, double tau0_s) {
  allan::StreamOptions so;
  so.kind = allan::Kind::oadev;
  so.tau0_s = tau0_s;
  so.factors = allan::octave_factors(so.kind, std::size_t{1} << 42);
  so.threads = 1;
  allan::StreamingAllan est(so);
  std::vector<std::size_t> cuts;
  for (std::size_t k = 65536; k < r.y.size(); k += 65536) cuts.push_back(k);
  cuts.insert(cuts.end(), r.gap_rows.begin(), r.gap_rows.end());
  cuts.push_back(r.y.size());
  std::sort(cuts.begin(), cuts.end());
  std::size_t b = 0;
  for (std::size_t c : cuts) {
    if (c > b) est.push_rate(std::span<const double>(r.y.data() + b, c - b));
    b = c;
    if (std::find(r.gap_rows.begin(), r.gap_rows.end(), c) != r.gap_rows.end()) est.break_segment();
  }
  est.set_tau0(tau0_s);
  return est.results();
}

}  // namespace

TEST(AllanApp, PushesCutAtEvery65536thRowAndAtGapsWhateverTheReads) {
  const test::ScratchDir d("allan-pushes");
  const fs::path csv = d / "gaps.csv";
  // 131072: a push boundary; 140000, 140001: back to back; 10000: inside the clock probe.
  const Record rec = write_record(csv, 250000, {10000, 131072, 140000, 140001, 200000});
  app::AllanRequest q;
  q.file = csv;
  const app::AllanResult res = app::allan(q);
  ASSERT_EQ(res.channels.size(), 1u);
  ASSERT_EQ(res.gaps.size(), rec.gap_rows.size());
  EXPECT_EQ(res.segments, rec.gap_rows.size() + 1);
  const auto& pts = res.channels[0].points;
  ASSERT_GE(pts.size(), 10u);
  ASSERT_EQ(pts.front().m, 1u);
  const auto expected = by_hand(rec, pts.front().tau_s);  // the app's tau0: mean interval in the segments
  std::size_t compared = 0;
  for (const auto& p : pts)
    for (const auto& e : expected)
      if (e.m == p.m) {
        EXPECT_EQ(p.dev, e.dev) << "m = " << p.m;  // bit for bit, not within a tolerance
        EXPECT_EQ(p.n_terms, e.n_terms) << "m = " << p.m;
        ++compared;
      }
  EXPECT_EQ(compared, pts.size());
}
