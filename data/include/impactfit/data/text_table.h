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

// Like ParseFiniteDouble, but says why a token is refused.
enum class NumberStatus { kOk, kEmpty, kNotANumber, kNotFinite };
NumberStatus ParseNumber(std::string_view token, double* value);

// The most frequent of ',', ';' and '\t' in a header line (',' when none
// occurs; ties go to the earlier in that list).
char DetectDelimiter(std::string_view header);
// Removes one pair of surrounding double quotes ("Force [kN]" -> Force [kN]).
std::string_view Unquote(std::string_view field);

}  // namespace impactfit::data
