#pragma once
// How many cores this process may run threads on: the one count every parallel stage sizes itself by.

namespace memsnav {

/// Cores this process may run on, at least 1: its CPU affinity (`taskset`, cgroup cpusets) where the
/// system reports one, else std::thread::hardware_concurrency(). Not the machine's core count: a
/// process pinned to one core of a 64-core machine gets 1.
unsigned usable_cores();

}  // namespace memsnav
