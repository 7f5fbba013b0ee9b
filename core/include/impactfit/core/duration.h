// Durations as users write them on the command line: "90" or "90s"
// (seconds), "30m", "1.5h", "1h30m", "2h15m10s". Units s, m (minutes), h,
// each at most once and in that order from the largest; numbers may have
// a decimal part; no sign, no spaces.
#pragma once

#include <cctype>
#include <charconv>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>

namespace impactfit {

// Seconds, or nullopt when `text` is not a duration (empty, a unit out of
// order or repeated, a negative or non-finite number, trailing text).
inline std::optional<double> ParseDurationSeconds(std::string_view text) {
  if (text.empty()) return std::nullopt;
  double total = 0;
  int last_rank = 4;  // h = 3, m = 2, s = 1
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t j = i;
    while (j < text.size() && (std::isdigit(static_cast<unsigned char>(text[j])) || text[j] == '.')) ++j;
    if (j == i) return std::nullopt;
    double x = 0;
    const auto [end, ec] = std::from_chars(text.data() + i, text.data() + j, x);
    if (ec != std::errc() || end != text.data() + j || !std::isfinite(x) || x < 0) return std::nullopt;
    double unit = 1;
    int rank = 0;
    if (j == text.size()) {
      if (last_rank != 4) return std::nullopt;  // a bare number only alone: "90"
      rank = 0;
    } else {
      switch (text[j]) {
        case 'h': unit = 3600; rank = 3; break;
        case 'm': unit = 60; rank = 2; break;
        case 's': unit = 1; rank = 1; break;
        default: return std::nullopt;
      }
      if (rank >= last_rank) return std::nullopt;
      ++j;
    }
    last_rank = rank;
    total += x * unit;
    i = j;
  }
  return total;
}

// "1 h 42 min", "12 min 5 s", "48 s": a duration for people.
inline std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long long s = std::llround(seconds);
  const long long h = s / 3600, m = (s % 3600) / 60, r = s % 60;
  if (h > 0) return std::to_string(h) + " h " + std::to_string(m) + " min";
  if (m > 0) return std::to_string(m) + " min " + std::to_string(r) + " s";
  return std::to_string(r) + " s";
}

}  // namespace impactfit
