// Small text helpers shared by the CLI and the benchmark programs.
#pragma once

#include <cstdarg>
#include <cstdio>
#include <ostream>
#include <string>

namespace impactfit {

// printf into a std::string (any length).
__attribute__((format(printf, 1, 2))) inline std::string Printf(const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  std::string out(n > 0 ? static_cast<std::size_t>(n) : 0, '\0');
  if (n > 0) std::vsnprintf(out.data(), out.size() + 1, format, args);
  va_end(args);
  return out;
}

// "error: <line>" for each line of a (possibly multi-line) message.
inline void PrintErrorLines(std::ostream& os, const std::string& message) {
  std::size_t start = 0;
  while (start <= message.size()) {
    const std::size_t end = message.find('\n', start);
    os << "error: " << message.substr(start, end - start) << '\n';
    if (end == std::string::npos) break;
    start = end + 1;
  }
}

}  // namespace impactfit
