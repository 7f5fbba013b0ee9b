#include "impactfit/pipeline/campaign_schedule.h"

#include <algorithm>
#include <stdexcept>

namespace impactfit::pipeline {

TaskQueue::TaskQueue(std::vector<Task> tasks, const std::vector<bool>& pending)
    : tasks_(std::move(tasks)), state_(tasks_.size(), State::kSucceeded) {
  if (pending.size() != tasks_.size()) throw std::invalid_argument("TaskQueue: sizes differ");
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    if (tasks_[i].prerequisite && *tasks_[i].prerequisite >= tasks_.size())
      throw std::invalid_argument("TaskQueue: prerequisite out of range");
    if (pending[i]) {
      state_[i] = State::kPending;
      order_.push_back(i);
    }
  }
  std::stable_sort(order_.begin(), order_.end(), [this](std::size_t a, std::size_t b) {
    if (tasks_[a].group != tasks_[b].group) return tasks_[a].group < tasks_[b].group;
    return tasks_[a].cost > tasks_[b].cost;
  });
}

TaskQueue::Next TaskQueue::Take() {
  bool any_pending = false;
  for (std::size_t i : order_) {
    if (state_[i] != State::kPending) continue;
    any_pending = true;
    const auto& pre = tasks_[i].prerequisite;
    if (pre && state_[*pre] != State::kSucceeded) continue;
    state_[i] = State::kRunning;
    return {Kind::kRun, i};
  }
  return {any_pending ? Kind::kWait : Kind::kDone, 0};
}

std::vector<std::size_t> TaskQueue::Finish(std::size_t task, bool succeeded) {
  if (task >= tasks_.size() || state_[task] != State::kRunning)
    throw std::logic_error("TaskQueue::Finish: task not running");
  state_[task] = succeeded ? State::kSucceeded : State::kFailed;
  std::vector<std::size_t> cancelled;
  if (succeeded) return cancelled;
  // Cancel the dependants, transitively (a chain is at most a few long).
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i : order_) {
      const auto& pre = tasks_[i].prerequisite;
      if (state_[i] == State::kPending && pre &&
          (state_[*pre] == State::kFailed || state_[*pre] == State::kCancelled)) {
        state_[i] = State::kCancelled;
        cancelled.push_back(i);
        changed = true;
      }
    }
  }
  return cancelled;
}

SlotGate::SlotGate(int capacity) : capacity_(std::max(1, capacity)) {}

void SlotGate::Acquire(std::unique_lock<std::mutex>& lock, std::condition_variable& changed, int width) {
  if (reserved_) throw std::logic_error("SlotGate::Acquire: another caller is waiting");
  const int w = std::clamp(width, 1, capacity_);
  reserved_ = true;
  changed.wait(lock, [&] { return busy_ + w <= capacity_; });
  reserved_ = false;
  busy_ += w;
  changed.notify_all();  // the workers held back by Reserved() may go on
}

void SlotGate::Release(std::condition_variable& changed, int width) {
  const int w = std::clamp(width, 1, capacity_);
  if (w > busy_) throw std::logic_error("SlotGate::Release: more slots than taken");
  busy_ -= w;
  changed.notify_all();
}

std::size_t TaskQueue::pending() const {
  return static_cast<std::size_t>(std::count(state_.begin(), state_.end(), State::kPending));
}

}  // namespace impactfit::pipeline
