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
#include "impactfit/pipeline/option_values.h"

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

using pipeline::ParseNumberOption;
using pipeline::ParseOptionalNumber;

// The coefficient set of --coeffs (the published file without it) read with
// ReadPredictionCoefficients, with --um (already parsed: `um`, > 0) applied;
// *path receives the file's name. Shared by every case of `predict --batch`.
fit::CoefficientSet LoadCaseCoefficients(const CaseOptions& o, const std::optional<double>& um,
                                         std::string* path);

// --contact-height exponential|hyperbolic|tbar (the forms of Eq. 17,
// `hyperbolic` only where `with_hyperbolic`) into *shape; empty when absent.
CLI::Option* AddContactHeightOption(CLI::App* cmd, std::string* shape, const std::string& what,
                                    bool with_hyperbolic);

// The contact height to use with `set`: the --contact-height given (`given`
// non-empty) or else the coefficient file's (its key contact_height_shape).
// When both are there and differ, one warning line on stderr naming both;
// the option wins. A file without the key (the published one) states no
// form: no warning.
fit::ContactHeightShape ResolveContactHeight(const std::string& given,
                                             const fit::CoefficientSet& set,
                                             const std::string& coefficients_path);

// The coefficient set for prediction from a coefficient file. A refit
// (`fit -o`, `recalibrate`) may hold coefficients its data could not identify
// ("value": null): each is replaced by its published value (the file's
// "published" key) with one warning line on stderr naming it and the reason,
// so a partial refit stays usable. Throws InputError for a bad file.
fit::CoefficientSet ReadPredictionCoefficients(const std::filesystem::path& path);

}  // namespace impactfit::apps
