// The campaign's task queue (pipeline/campaign_schedule.h): largest first,
// prerequisites, waiting and cancellation.
#include "impactfit/pipeline/campaign_schedule.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace impactfit::pipeline {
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

// SlotGate (--jobs auto): a wide task waits for the running ones and holds
// the gate (Reserved) so that no narrow task starts before it.
TEST(SlotGate, AWideTaskWaitsForTheNarrowOnesAndNoneOvertakesIt) {
  std::mutex mutex;
  std::condition_variable changed;
  SlotGate gate(2);
  std::unique_lock<std::mutex> lock(mutex);
  gate.Acquire(lock, changed, 1);  // a narrow task runs
  EXPECT_EQ(gate.busy(), 1);
  std::atomic<bool> wide_running{false};
  std::thread wide([&] {
    std::unique_lock<std::mutex> l(mutex);
    gate.Acquire(l, changed, 2);
    wide_running = true;
  });
  // The wide task is waiting (up to 2 s for its thread to get there): the
  // gate is reserved, one slot is still free.
  for (int k = 0; k < 2000 && !gate.Reserved() && !wide_running; ++k)
    changed.wait_for(lock, std::chrono::milliseconds(1));
  EXPECT_TRUE(gate.Reserved());
  EXPECT_FALSE(wide_running);
  EXPECT_EQ(gate.busy(), 1);
  gate.Release(changed, 1);  // the narrow task ends: the wide one starts
  lock.unlock();
  wide.join();
  lock.lock();
  EXPECT_TRUE(wide_running);
  EXPECT_EQ(gate.busy(), 2);
  gate.Release(changed, 2);
  EXPECT_EQ(gate.busy(), 0);
  EXPECT_THROW(gate.Release(changed, 1), std::logic_error);  // nothing taken
}

TEST(SlotGate, WorkersNeverExceedTheCapacityAndAWideTaskRunsAlone) {
  // Three workers drain tasks of widths 1 and 3 (3 = all slots) through the
  // same loop as the campaign's runner; each task checks what runs beside it.
  const std::vector<int> widths = {3, 1, 1, 3, 1, 1, 1, 3, 3, 1, 1, 1, 1, 3, 1, 1, 1, 1, 1, 3};
  std::mutex mutex;
  std::condition_variable changed;
  SlotGate gate(3);
  std::size_t next = 0;
  int in_use = 0, max_in_use = 0, wide_beside_others = 0, done = 0;
  auto worker = [&] {
    for (;;) {
      std::unique_lock<std::mutex> lock(mutex);
      changed.wait(lock, [&] { return !gate.Reserved(); });
      if (next == widths.size()) return;
      const int w = widths[next++];
      gate.Acquire(lock, changed, w);
      in_use += w;
      max_in_use = std::max(max_in_use, in_use);
      if (w == 3 && in_use != 3) ++wide_beside_others;
      lock.unlock();
      std::this_thread::sleep_for(std::chrono::milliseconds(w == 3 ? 3 : 1));
      lock.lock();
      if (w == 3 && in_use != 3) ++wide_beside_others;
      in_use -= w;
      ++done;
      gate.Release(changed, w);
    }
  };
  std::vector<std::thread> team;
  for (int t = 0; t < 3; ++t) team.emplace_back(worker);
  for (auto& t : team) t.join();
  EXPECT_EQ(done, static_cast<int>(widths.size()));
  EXPECT_EQ(max_in_use, 3);
  EXPECT_EQ(wide_beside_others, 0);
  EXPECT_EQ(gate.busy(), 0);
  EXPECT_FALSE(gate.Reserved());
}

}  // namespace
}  // namespace impactfit::pipeline
