// The order in which `campaign` hands out its work, local (threads) or over
// MPI ranks alike: a list-scheduling queue, largest task first, dynamic
// assignment (a free worker takes the next ready task), with at most one
// prerequisite per task (an impact case waits for the confined test of its
// porosity, whose u_m goes into its config).
//
// Order: tasks of a lower `group` first (the confined tests are group 0:
// they gate the impact cases; with `--jobs auto` the cases run on all cores
// are group 1, the others 2), then by decreasing estimated cost, then by
// their index (campaign order). Largest-first (LPT) bounds the makespan by
// 4/3 of the optimum for independent tasks and, unlike campaign order, does
// not leave the biggest case (n0 = 0.40, h0 = 2 m rows) for the end when
// the other workers have nothing left to do.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <optional>
#include <vector>

namespace impactfit::pipeline {

class TaskQueue {
 public:
  struct Task {
    int group = 1;
    double cost = 0.0;
    std::optional<std::size_t> prerequisite;  // index of a task that must succeed first
  };
  enum class Kind { kRun, kWait, kDone };
  struct Next {
    Kind kind = Kind::kDone;
    std::size_t task = 0;  // with kRun
  };

  // `pending[i]` false: task i needs no run (already complete) and counts as
  // succeeded for the tasks that depend on it.
  TaskQueue(std::vector<Task> tasks, const std::vector<bool>& pending);

  // The first pending task, in priority order, whose prerequisite has
  // succeeded; kWait when every pending task waits for a running one; kDone
  // when nothing is pending.
  Next Take();
  // Marks a taken task finished. When it failed, the pending tasks that
  // depend on it (directly or not) are cancelled and returned, in order.
  std::vector<std::size_t> Finish(std::size_t task, bool succeeded);

  // The pending tasks in the order they would be handed out, ignoring prerequisites.
  const std::vector<std::size_t>& order() const { return order_; }
  std::size_t pending() const;

 private:
  enum class State { kPending, kRunning, kSucceeded, kFailed, kCancelled };
  std::vector<Task> tasks_;
  std::vector<State> state_;
  std::vector<std::size_t> order_;
};

// The cores of the local runner shared by tasks of different widths
// (`campaign --jobs auto`): a task holds `width` of the `capacity` slots
// while it runs. Acquire blocks until they are free; while one caller waits
// in Acquire, Reserved() is true and the other workers take no new task, so
// a wide task is not overtaken for ever by narrow ones. Every call is made
// with `lock` held on the one mutex that guards the gate (the campaign's);
// `changed` is notified whenever slots are freed or a wait ends.
class SlotGate {
 public:
  explicit SlotGate(int capacity);
  bool Reserved() const { return reserved_; }
  // Waits until `width` slots (at most the capacity) are free and takes them.
  // Precondition: !Reserved().
  void Acquire(std::unique_lock<std::mutex>& lock, std::condition_variable& changed, int width);
  void Release(std::condition_variable& changed, int width);
  int busy() const { return busy_; }

 private:
  int capacity_, busy_ = 0;
  bool reserved_ = false;
};

}  // namespace impactfit::pipeline
