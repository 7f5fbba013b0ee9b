// Options shared by the subcommands that take one impact case
// (predict, check): the five inputs, material overrides, coefficient file.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "impactfit/core/error.h"
#include <filesystem>

#include "impactfit/fit/coefficients.h"
#include "impactfit/fit/loading_function.h"

namespace impactfit::apps {

struct CaseOptions {
  // Kept as text and parsed strictly, so that errors can name the option.
  std::string h0, alpha0, u0, n0, L, D, rho_s, um;
  std::string case_id, campaign, coeffs;
};

void AddCaseOptions(CLI::App* cmd, CaseOptions* o);

struct ResolvedCase {
  fit::ImpactCase impact;
  fit::CoefficientSet coefficients;
  std::string label;  // "T01 (C22)" or "explicit inputs"
  std::string coefficients_path;
};

// Parses and validates; throws InputError listing every problem.
ResolvedCase ResolveCase(const CaseOptions& o);

// Strict number parse of an option value; throws InputError naming the option.
double ParseNumberOption(const std::string& option, const std::string& text);

// The same for an optional option: nullopt when `text` is empty; a bad value
// is added to *errors (so every problem is reported at once) and gives nullopt.
std::optional<double> ParseOptionalNumber(const std::string& option, const std::string& text,
                                          Violations* errors);

// The coefficient set of --coeffs (the published file without it) read with
// ReadPredictionCoefficients, with --um (already parsed: `um`, > 0) applied;
// *path receives the file's name. Shared by every case of `predict --batch`.
fit::CoefficientSet LoadCaseCoefficients(const CaseOptions& o, const std::optional<double>& um,
                                         std::string* path);

// The coefficient set for prediction from a coefficient file. A refit
// (`fit -o`, `recalibrate`) may hold coefficients its data could not identify
// ("value": null): each is replaced by its published value (the file's
// "published" key) with one warning line on stderr naming it and the reason,
// so a partial refit stays usable. Throws InputError for a bad file.
fit::CoefficientSet ReadPredictionCoefficients(const std::filesystem::path& path);

}  // namespace impactfit::apps
