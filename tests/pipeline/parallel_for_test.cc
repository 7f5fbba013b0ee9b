// core/parallel_for.h: every index once, on the threads asked for, the
// lowest failing index's exception rethrown after all have run.
#include "impactfit/core/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace impactfit {
namespace {

TEST(ParallelFor, EveryIndexOnceForAnyThreadCount) {
  for (int threads : {1, 2, 3, 8}) {
    std::vector<int> calls(37, 0);
    ParallelFor(calls.size(), threads, [&](std::size_t i) { ++calls[i]; });
    for (std::size_t i = 0; i < calls.size(); ++i) EXPECT_EQ(calls[i], 1) << "threads " << threads << " i " << i;
  }
  int none = 0;
  ParallelFor(0, 4, [&](std::size_t) { ++none; });
  EXPECT_EQ(none, 0);
}

TEST(ParallelFor, UsesTheThreadsAskedForAndNoMore) {
  std::mutex m;
  std::set<std::thread::id> seen;
  std::atomic<int> waiting{0};
  // Each call waits (up to 10 s) until the other has started: with two
  // threads running at once both calls see two ids.
  ParallelFor(2, 2, [&](std::size_t) {
    {
      const std::lock_guard<std::mutex> lock(m);
      seen.insert(std::this_thread::get_id());
    }
    ++waiting;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (waiting.load() < 2 && std::chrono::steady_clock::now() < give_up) std::this_thread::yield();
  });
  EXPECT_EQ(seen.size(), 2u);
  seen.clear();
  ParallelFor(5, 1, [&](std::size_t) { seen.insert(std::this_thread::get_id()); });
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(*seen.begin(), std::this_thread::get_id());
}

TEST(ParallelFor, TheLowestFailingIndexIsRethrownAfterAllRan) {
  std::vector<int> calls(10, 0);
  try {
    ParallelFor(calls.size(), 2, [&](std::size_t i) {
      ++calls[i];
      if (i == 7 || i == 3) throw std::runtime_error("index " + std::to_string(i));
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "index 3");
  }
  for (int c : calls) EXPECT_EQ(c, 1);
}

}  // namespace
}  // namespace impactfit
