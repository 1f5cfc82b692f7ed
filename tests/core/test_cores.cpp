// usable_cores(): the cores this process may run on (its affinity), which is what the allan command and
// the streaming estimator size their threads by; taskset and cpusets must be honoured.
#include <gtest/gtest.h>

#include <thread>

#if defined(__linux__)
#include <sched.h>
#endif

#include "memsnav/core/cores.hpp"

TEST(UsableCores, AtLeastOneAndNoMoreThanTheMachineHas) {
  const unsigned n = memsnav::usable_cores();
  EXPECT_GE(n, 1u);
  if (std::thread::hardware_concurrency() > 0) {
    EXPECT_LE(n, std::thread::hardware_concurrency());
  }
}

#if defined(__linux__)
// The affinity is per thread on Linux: a thread pinned to one core counts 1 whatever the machine has,
// and the process's other threads keep their own count.
TEST(UsableCores, FollowsTheAffinityOfTheCallingThread) {
  cpu_set_t all;
  CPU_ZERO(&all);
  ASSERT_EQ(sched_getaffinity(0, sizeof all, &all), 0);
  const unsigned before = memsnav::usable_cores();
  EXPECT_EQ(before, static_cast<unsigned>(CPU_COUNT(&all)));
  int first = 0;
  while (!CPU_ISSET(first, &all)) ++first;
  unsigned pinned = 0;
  std::thread t([&] {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(first, &one);
    if (sched_setaffinity(0, sizeof one, &one) == 0) pinned = memsnav::usable_cores();
  });
  t.join();
  EXPECT_EQ(pinned, 1u);
  EXPECT_EQ(memsnav::usable_cores(), before);
}
#endif
