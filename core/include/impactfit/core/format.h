// Small text helpers shared by the CLI and the benchmark programs.
#pragma once

#include <charconv>
#include <cmath>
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

// The one number formatter of messages, tables and reports.
// digits == 0: the shortest text that reads back as the same double
// (std::to_chars, e.g. 0.1, 1e-05, 1234.5); digits > 0: printf's "%.<digits>g"
// (so 6 is "%g" and what a default std::ostream prints).
inline std::string FormatNumber(double v, int digits = 0) {
  if (digits <= 0) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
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
