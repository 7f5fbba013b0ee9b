// A barrier for the engine's thread team that spins before it sleeps.
//
// The engine keeps one OpenMP team for a whole Run/Advance and synchronises
// it many times per step (the fused passes, the rebuild's serial sections).
// libgomp's own barrier under OMP_WAIT_POLICY=passive puts a waiting thread
// to sleep at once (a futex), and waking it cost 10-40 us on this 2-vCPU
// host, against a step of about 300 us for 30,000 grains. This one spins
// (with `pause`, yielding now and then, so that an oversubscribed core lets
// another thread run) for at most `spin_limit` before sleeping on the
// generation counter (std::atomic::wait, a futex on Linux); so it spins for
// the usual waits (imbalance of a step, a serial section) and sleeps only
// through long ones (a sample written to disk). Whatever OMP_WAIT_POLICY
// says, a waiting thread uses its core for at most spin_limit per wait.
//
// Every thread of the team calls Wait(); it returns once all `size` threads
// have arrived, and every write before any thread's Wait() is visible after
// every thread's Wait() (acquire/release on the generation).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

namespace impactfit::dem {

class SpinBarrier {
 public:
  static constexpr std::chrono::microseconds kDefaultSpinLimit{200};

  // Not while any thread waits.
  void Reset(int size, std::chrono::microseconds spin_limit = kDefaultSpinLimit) {
    size_ = size;
    spin_limit_ = spin_limit;
    count_.store(0, std::memory_order_relaxed);
  }

  void Wait() {
    if (size_ <= 1) return;
    const std::uint32_t generation = generation_.load(std::memory_order_acquire);
    if (count_.fetch_add(1, std::memory_order_acq_rel) + 1 == size_) {
      // The last to arrive: reset the count before the release, so that a
      // thread leaving this barrier and arriving at the next counts from 0.
      count_.store(0, std::memory_order_relaxed);
      generation_.store(generation + 1, std::memory_order_seq_cst);
      if (sleepers_.load(std::memory_order_seq_cst) > 0) generation_.notify_all();
      return;
    }
    const auto start = std::chrono::steady_clock::now();
    for (std::uint32_t k = 1;; ++k) {
      if (generation_.load(std::memory_order_acquire) != generation) return;
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
      if ((k & 255) == 0) {
        if (std::chrono::steady_clock::now() - start > spin_limit_) break;
        std::this_thread::yield();
      }
    }
    sleepers_.fetch_add(1, std::memory_order_seq_cst);
    while (generation_.load(std::memory_order_seq_cst) == generation) {
      generation_.wait(generation, std::memory_order_seq_cst);
    }
    sleepers_.fetch_sub(1, std::memory_order_seq_cst);
  }

 private:
  int size_ = 1;
  std::chrono::microseconds spin_limit_ = kDefaultSpinLimit;
  // The arrivals' counter and the generation the waiters spin on, on
  // cache lines of their own.
  alignas(64) std::atomic<int> count_{0};
  alignas(64) std::atomic<std::uint32_t> generation_{0};
  std::atomic<int> sleepers_{0};
};

}  // namespace impactfit::dem
