// The campaign's task queue (apps/campaign_schedule.h): largest first,
// prerequisites, waiting and cancellation.
#include "campaign_schedule.h"

#include <gtest/gtest.h>

#include <vector>

namespace impactfit::apps {
namespace {

using Kind = TaskQueue::Kind;

std::vector<std::size_t> Drain(TaskQueue& q) {
  std::vector<std::size_t> order;
  for (TaskQueue::Next n = q.Take(); n.kind == Kind::kRun; n = q.Take()) {
    order.push_back(n.task);
    q.Finish(n.task, true);
  }
  return order;
}

TEST(TaskQueue, LargestCostFirstTiesInIndexOrder) {
  TaskQueue q({{1, 5.0, {}}, {1, 50.0, {}}, {1, 5.0, {}}, {1, 20.0, {}}}, {true, true, true, true});
  EXPECT_EQ(Drain(q), (std::vector<std::size_t>{1, 3, 0, 2}));
  EXPECT_EQ(q.Take().kind, Kind::kDone);
}

TEST(TaskQueue, LowerGroupFirstWhateverTheCost) {
  TaskQueue q({{1, 100.0, {}}, {0, 1.0, {}}, {0, 2.0, {}}}, {true, true, true});
  EXPECT_EQ(Drain(q), (std::vector<std::size_t>{2, 1, 0}));
}

TEST(TaskQueue, CompleteTasksAreSkippedAndCountAsSucceeded) {
  // Task 0 (a confined test) is complete: its dependants run at once.
  TaskQueue q({{0, 0.0, {}}, {1, 1.0, 0}, {1, 3.0, 0}}, {false, true, true});
  EXPECT_EQ(q.pending(), 2u);
  EXPECT_EQ(Drain(q), (std::vector<std::size_t>{2, 1}));
}

TEST(TaskQueue, DependantsWaitForARunningPrerequisite) {
  // 0, 1: confined tests; 2, 3 depend on 0, task 4 on 1.
  TaskQueue q({{0, 0.0, {}}, {0, 0.0, {}}, {1, 9.0, 0}, {1, 1.0, 0}, {1, 5.0, 1}},
              {true, true, true, true, true});
  TaskQueue::Next a = q.Take(), b = q.Take();
  EXPECT_EQ(a.task, 0u);
  EXPECT_EQ(b.task, 1u);
  EXPECT_EQ(q.Take().kind, Kind::kWait);  // everything else waits for 0 or 1
  q.Finish(1, true);
  TaskQueue::Next c = q.Take();  // 4 is ready; 2 (larger) still waits for 0
  ASSERT_EQ(c.kind, Kind::kRun);
  EXPECT_EQ(c.task, 4u);
  EXPECT_EQ(q.Take().kind, Kind::kWait);
  q.Finish(0, true);
  EXPECT_EQ(q.Take().task, 2u);
  EXPECT_EQ(q.Take().task, 3u);
  EXPECT_EQ(q.Take().kind, Kind::kDone);  // nothing pending: 2, 3, 4 run elsewhere
  q.Finish(2, true);
  q.Finish(3, true);
  q.Finish(4, false);  // a failed impact case cancels nothing
  EXPECT_EQ(q.Take().kind, Kind::kDone);
}

TEST(TaskQueue, AFailedPrerequisiteCancelsItsDependantsOnly) {
  TaskQueue q({{0, 0.0, {}}, {0, 0.0, {}}, {1, 9.0, 0}, {1, 1.0, 1}, {1, 5.0, 0}},
              {true, true, true, true, true});
  EXPECT_EQ(q.Take().task, 0u);
  EXPECT_EQ(q.Take().task, 1u);
  EXPECT_EQ(q.Finish(0, false), (std::vector<std::size_t>{2, 4}));
  EXPECT_EQ(q.pending(), 1u);
  q.Finish(1, true);
  EXPECT_EQ(Drain(q), (std::vector<std::size_t>{3}));
  EXPECT_THROW(q.Finish(3, true), std::logic_error);  // not running any more
}

}  // namespace
}  // namespace impactfit::apps
