// Errors that cross module boundaries.
//
// InputError: the user's input is wrong (bad option value, infeasible case,
// malformed file). The CLI prints "error: <message>" and exits 2.
// Any other std::exception is a runtime failure: exit 1.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace impactfit {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Collects every violation of a config before reporting (hictk style), each
// as "field = value; must be ...".
class Violations {
 public:
  void Add(std::string message) { messages_.push_back(std::move(message)); }
  bool empty() const { return messages_.empty(); }
  const std::vector<std::string>& messages() const { return messages_; }
  // Throws InputError whose message holds every violation, one per line.
  void ThrowIfAny() const {
    if (messages_.empty()) return;
    std::string all;
    for (const auto& m : messages_) {
      if (!all.empty()) all += '\n';
      all += m;
    }
    throw InputError(all);
  }

 private:
  std::vector<std::string> messages_;
};

}  // namespace impactfit
