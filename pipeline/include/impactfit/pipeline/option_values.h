// Option values kept as text and parsed strictly, so that every error names
// its option and the accepted range. One message shape for every command:
//   OPTION = 'TEXT'; must be an integer in [LO, HI]
//   OPTION = 'TEXT': not a finite number
#pragma once

#include <optional>
#include <string>

#include "impactfit/core/error.h"

namespace impactfit::pipeline {

// The most threads a run, and the most jobs a campaign, may ask for (every
// command: simulate, campaign, recalibrate, wave-speed).
inline constexpr int kMaxThreads = 1024;

// Strict number parse of an option value; throws InputError naming the option.
double ParseNumberOption(const std::string& option, const std::string& text);

// The same for an optional option: nullopt when `text` is empty; a bad value
// is added to *errors (so every problem is reported at once) and gives nullopt.
std::optional<double> ParseOptionalNumber(const std::string& option, const std::string& text,
                                          Violations* errors);

// The one integer parser of the options: the whole of `text` a decimal
// integer in [lo, hi]. nullopt when `text` is empty; a bad value adds
// "OPTION = 'TEXT'; must be <alternatives>an integer in [LO, HI]" to *errors
// and gives nullopt. `alternatives` names other accepted words ("auto or ").
std::optional<long long> ParseIntegerOption(const std::string& option, const std::string& text,
                                            long long lo, long long hi, Violations* errors,
                                            const std::string& alternatives = "");

// The same for an option that has no "absent": empty text is refused too.
std::optional<long long> RequireIntegerOption(const std::string& option, const std::string& text,
                                              long long lo, long long hi, Violations* errors,
                                              const std::string& alternatives = "");

}  // namespace impactfit::pipeline
