// ParallelFor(n, threads, body): body(i) for every i in [0, n), on up to
// `threads` threads (the calling one among them) that take the next index
// in turn. Each call of body runs on one thread from start to end, so a body
// that writes only its own slot i gives results that do not depend on the
// thread count. An exception thrown by body(i) stops no other index; after
// all have run, the one of the lowest index is rethrown.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace impactfit {

template <class Body>
void ParallelFor(std::size_t n, int threads, Body&& body) {
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        body(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const std::size_t team_size = std::min<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), n);
  std::vector<std::thread> team;
  for (std::size_t t = 1; t < team_size; ++t) team.emplace_back(work);
  work();
  for (auto& t : team) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace impactfit
