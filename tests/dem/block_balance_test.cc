// BalanceBlocks (block_balance.h): the engine's split of its blocks among
// threads, from each thread's measured busy time.
#include "block_balance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace impactfit::dem {
namespace {

using Bounds = std::vector<std::size_t>;

TEST(BalanceBlocks, WithoutAMeasurementTheRangesHaveEqualBlockCounts) {
  Bounds bounds;
  std::vector<double> busy;
  BalanceBlocks(bounds, busy, 236, 2, 0.0);
  EXPECT_EQ(bounds, (Bounds{0, 118, 236}));
  ASSERT_EQ(busy.size(), 2u);
  EXPECT_EQ(busy[0], 0.0);
  BalanceBlocks(bounds, busy, 10, 3, 0.0);  // another block and thread count
  EXPECT_EQ(bounds, (Bounds{0, 3, 6, 10}));
  BalanceBlocks(bounds, busy, 7, 1, 0.0);
  EXPECT_EQ(bounds, (Bounds{0, 7}));
}

TEST(BalanceBlocks, TheBoundaryMovesToWhereTheMeasuredWorkSplitsEvenly) {
  // Thread 1 took three times as long on its 118 blocks as thread 0 on its
  // 118: total 4 units, half of it is 1 unit of thread 0's range plus 1 of
  // thread 1's, i.e. a third of the way into thread 1's old range.
  Bounds bounds{0, 118, 236};
  std::vector<double> busy{1e-3, 3e-3};
  BalanceBlocks(bounds, busy, 236, 2, 0.0);
  EXPECT_EQ(bounds, (Bounds{0, 157, 236}));  // 118 + 118 / 3 = 157.3
  EXPECT_EQ(busy, (std::vector<double>{0.0, 0.0}));
  // The other way round, and a balanced measurement leaves it in place.
  busy = {3.0, 1.0};
  bounds = {0, 100, 200};
  BalanceBlocks(bounds, busy, 200, 2, 0.0);
  EXPECT_EQ(bounds, (Bounds{0, 67, 200}));  // 2 units = 2/3 of thread 0's 100 blocks
  busy = {2.0, 2.0};
  BalanceBlocks(bounds, busy, 200, 2, 0.0);
  EXPECT_EQ(bounds, (Bounds{0, 67, 200}));
}

TEST(BalanceBlocks, ThreeThreadsEachGetAThirdOfTheWork) {
  // Work per block, uniform within each old range: 1, 1, 4 per block over
  // [0, 10), [10, 20), [20, 30): total 60; thirds at 20 and 40 units, i.e.
  // block 20 and 20 + 20 / 4 = 25.
  Bounds bounds{0, 10, 20, 30};
  std::vector<double> busy{10.0, 10.0, 40.0};
  BalanceBlocks(bounds, busy, 30, 3, 0.0);
  EXPECT_EQ(bounds, (Bounds{0, 20, 25, 30}));
}

TEST(BalanceBlocks, EveryThreadKeepsAtLeastOneBlock) {
  // Thread 0's single block took all the time: the even split would put both
  // boundaries inside it (at 1/3 and 2/3 of block 0); each thread keeps one.
  Bounds bounds{0, 1, 2, 3};
  std::vector<double> busy{1.0, 1e-9, 1e-9};
  BalanceBlocks(bounds, busy, 3, 3, 0.0);
  EXPECT_EQ(bounds, (Bounds{0, 1, 2, 3}));
  bounds = {0, 1, 2, 10};
  busy = {1e-9, 1e-9, 1.0};  // the last thread's 8 blocks hold all the work
  BalanceBlocks(bounds, busy, 10, 3, 0.0);
  EXPECT_EQ(bounds, (Bounds{0, 5, 7, 10}));  // 2 + 8/3 = 4.67 -> 5, 2 + 16/3 = 7.33 -> 7
}

TEST(BalanceBlocks, AnUnusableMeasurementFallsBackToEqualCounts) {
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity()}) {
    Bounds bounds{0, 50, 100};
    std::vector<double> busy{1.0, bad};
    BalanceBlocks(bounds, busy, 100, 2, 0.0);
    EXPECT_EQ(bounds, (Bounds{0, 50, 100})) << "busy " << bad;
    bounds = {0, 30, 100};
    busy = {bad, 1.0};
    BalanceBlocks(bounds, busy, 100, 2, 0.0);
    EXPECT_EQ(bounds, (Bounds{0, 50, 100})) << "busy " << bad;
  }
}

TEST(BalanceBlocks, ASplitWithinTheToleranceStaysWhereItIs) {
  Bounds bounds{0, 118, 236};
  std::vector<double> busy{1.0, 1.05};  // busiest 2.4 % over the mean
  BalanceBlocks(bounds, busy, 236, 2, 0.03);
  EXPECT_EQ(bounds, (Bounds{0, 118, 236}));
  EXPECT_EQ(busy, (std::vector<double>{0.0, 0.0}));
  busy = {1.0, 1.05};
  BalanceBlocks(bounds, busy, 236, 2, 0.02);  // beyond a 2 % tolerance: moves
  EXPECT_EQ(bounds, (Bounds{0, 121, 236}));   // 118 + 118 x 0.025 / 1.05 = 120.8
  busy = {1.0, 1.2};                          // 9 % over the mean: moves
  BalanceBlocks(bounds, busy, 236, 2, 0.03);
  EXPECT_EQ(bounds, (Bounds{0, 131, 236}));  // 121 + 115 x 0.1 / 1.2 = 130.6
}

}  // namespace
}  // namespace impactfit::dem
