#pragma once
// Seeded, reproducible randomness. Every simulation takes a seed; independent streams (per run, per
// sensor, per error source) are derived from it with splitmix64 so that switching one error model on
// or off does not change the random numbers drawn by the others.
#include <cstdint>
#include <random>

namespace memsnav::sim {

/// splitmix64 step: a well-mixed 64-bit value from any 64-bit input.
std::uint64_t splitmix64(std::uint64_t x);

/// Seed of the independent stream `stream` derived from `seed` (e.g. stream = run index * 64 + source).
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream);

/// The engine used everywhere in the simulator.
using Engine = std::mt19937_64;

inline Engine make_engine(std::uint64_t seed, std::uint64_t stream) { return Engine(derive_seed(seed, stream)); }

}  // namespace memsnav::sim
