// The per-case table of a leave-one-case-out cross-validation
// (fit/cross_validation.h) as CSV, written atomically. Columns:
//   id, then for pub (published coefficients) and cv (refitted without the
//   case): nrmse, peak_error, impulse_error, residual_error (signed,
//   relative: predicted/measured - 1; empty when unknown), then
//   measured_peak_kN_per_m, measured_impulse_kNs_per_m, note.
#pragma once

#include <filesystem>

#include "impactfit/fit/cross_validation.h"

namespace impactfit::data {

inline constexpr const char* kCrossValidationHeader =
    "id,nrmse_pub,nrmse_cv,peak_error_pub,peak_error_cv,impulse_error_pub,impulse_error_cv,"
    "residual_error_pub,residual_error_cv,measured_peak_kN_per_m,measured_impulse_kNs_per_m,note";

void WriteCrossValidationCsv(const std::filesystem::path& path,
                             const fit::CrossValidationResult& result);

}  // namespace impactfit::data
