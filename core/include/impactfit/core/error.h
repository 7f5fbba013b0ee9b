// Errors that cross module boundaries.
//
// InputError: the user's input is wrong (bad option value, infeasible case,
// malformed file). The CLI prints "error: <message>" and exits 2.
// Any other std::exception is a runtime failure: exit 1.
#pragma once

#include <stdexcept>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace impactfit {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Collects every violation of a config before reporting (hictk style), each
// as "field = value; must be ...". The one shape of every Validate() in the
// project: `Violations Validate() const`, a nested config's violations
// appended with the name of the member that holds it as a prefix
// ("material.young_modulus = ...").
class Violations {
 public:
  void Add(std::string message) { messages_.push_back(std::move(message)); }
  // Every violation of `other`, each prefixed with `prefix`.
  void Append(const Violations& other, std::string_view prefix = {}) {
    for (const std::string& m : other.messages_) messages_.push_back(std::string(prefix) + m);
  }
  bool empty() const { return messages_.empty(); }
  std::size_t size() const { return messages_.size(); }
  const std::string& operator[](std::size_t i) const { return messages_[i]; }
  const std::string& front() const { return messages_.front(); }
  std::vector<std::string>::const_iterator begin() const { return messages_.begin(); }
  std::vector<std::string>::const_iterator end() const { return messages_.end(); }
  const std::vector<std::string>& messages() const { return messages_; }
  // The violations in one line, separated by `separator`.
  std::string Joined(std::string_view separator = "; ") const {
    std::string all;
    for (const auto& m : messages_) {
      if (!all.empty()) all += separator;
      all += m;
    }
    return all;
  }
  // Throws InputError whose message holds every violation, one per line.
  void ThrowIfAny() const {
    if (!messages_.empty()) throw InputError(Joined("\n"));
  }

 private:
  std::vector<std::string> messages_;
};

}  // namespace impactfit
