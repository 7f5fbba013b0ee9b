#include "impactfit/pipeline/option_values.h"

#include <charconv>

#include "impactfit/data/text_table.h"

namespace impactfit::pipeline {

double ParseNumberOption(const std::string& option, const std::string& text) {
  const auto v = data::ParseFiniteDouble(text);
  if (!v) throw InputError(option + " = '" + text + "': not a finite number");
  return *v;
}

std::optional<double> ParseOptionalNumber(const std::string& option, const std::string& text,
                                          Violations* errors) {
  if (text.empty()) return std::nullopt;
  try {
    return ParseNumberOption(option, text);
  } catch (const InputError& e) {
    errors->Add(e.what());
    return std::nullopt;
  }
}

std::optional<long long> ParseIntegerOption(const std::string& option, const std::string& text,
                                            long long lo, long long hi, Violations* errors,
                                            const std::string& alternatives) {
  if (text.empty()) return std::nullopt;
  return RequireIntegerOption(option, text, lo, hi, errors, alternatives);
}

std::optional<long long> RequireIntegerOption(const std::string& option, const std::string& text,
                                              long long lo, long long hi, Violations* errors,
                                              const std::string& alternatives) {
  long long x = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), x);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || x < lo || x > hi) {
    errors->Add(option + " = '" + text + "'; must be " + alternatives + "an integer in [" +
                std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return std::nullopt;
  }
  return x;
}

}  // namespace impactfit::pipeline
