// ParallelFor: every index exactly once per range, ranges back to back (the negotiation runs
// dozens per control period), and a pool whose threads went to sleep wakes for the next range
// (a lost wake-up hangs: the tests run under CTest's timeout).
#include "dronegame/core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

namespace dronegame {
namespace {

TEST(ParallelFor, EveryIndexExactlyOnceOverManyRanges) {
  for (int threads : {1, 2, 3}) {
    ParallelFor pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (int round = 0; round < 2000; ++round) {
      const int n = (round * 7) % 37;  // 0 included
      std::vector<std::atomic<int>> hits(n);
      pool.Run(n, [&](int i) { hits[i].fetch_add(1); });
      for (int i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 1) << "threads " << threads << " round " << round;
    }
  }
}

TEST(ParallelFor, AnIdlePoolSleepsAndWakesForTheNextRange) {
  ParallelFor pool(2);
  std::atomic<int> count{0};
  pool.Run(4, [&](int) { count.fetch_add(1); });
  // Longer than the workers poll: they are asleep when the next range comes.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::atomic<int> slow{0};
  pool.Run(2, [&](int) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    slow.fetch_add(1);
  });
  EXPECT_EQ(count.load(), 4);
  EXPECT_EQ(slow.load(), 2);
}

}  // namespace
}  // namespace dronegame
