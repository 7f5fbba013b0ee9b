// Small text-table helpers shared by every CSV reader in data/: line
// splitting, trimming, and strict number parsing with std::from_chars.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace impactfit::data {

// Strips a UTF-8 BOM, a trailing CR and surrounding blanks.
std::string_view TrimLine(std::string_view line, bool first_line);
std::string_view Trim(std::string_view s);
std::vector<std::string_view> SplitFields(std::string_view line, char delimiter);
// The whole token must be a finite number.
std::optional<double> ParseFiniteDouble(std::string_view token);

}  // namespace impactfit::data
