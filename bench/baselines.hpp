#pragma once
// Baselines shared by several benchmarks: one definition each, in the file named.
#include <vector>

namespace memsnav::bench {

/// Textbook OADEV at octave taus (bench_allan.cpp): phase in memory, then one full pass over all
/// overlapping terms per tau, as allantools does. Input: rate samples at tau0 = 1 s. Returns the sum of
/// the deviations (to keep the work observable).
double textbook_octave(const std::vector<double>& y);

}  // namespace memsnav::bench
