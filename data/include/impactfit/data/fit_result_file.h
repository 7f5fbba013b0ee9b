// Writes the result of the staged law fits (fit/law_fits.h) as a coefficient
// file (coefficient_file.h format), the COEFFS.json of `impactfit fit`.
// Per coefficient: fitted value, standard error, 95 % CI, bootstrap CI, cases
// and termination where the law was fitted; no value ("value": null) and the
// reason where it is not identifiable (identifiable = false) or its fit did
// not converge (identifiable = true, termination says why): never a number;
// the start (published) value with
// fitted = false where its law was not requested. Constants and the validity
// domain come from `fitted_set` (fit::FittedCoefficientSet).
#pragma once

#include <filesystem>

#include "impactfit/fit/law_fits.h"

namespace impactfit::data {

void WriteFitResultFile(const std::filesystem::path& path, const fit::FitChainResult& result,
                        const fit::CoefficientSet& fitted_set);

}  // namespace impactfit::data
