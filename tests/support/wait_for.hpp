#pragma once
// Polls a condition until it holds or a timeout passes: for tests that watch another process or thread
// (a broker, a server, a recorder) without sleeping a fixed time.
#include <chrono>
#include <thread>

namespace memsnav::test {

/// True as soon as p() is true; false when `timeout` passed first. Checks every 10 ms.
template <class Pred>
bool wait_for(Pred p, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!p()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace memsnav::test
