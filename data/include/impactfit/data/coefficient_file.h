// Coefficient files (JSON): the published set in data/coefficients/ and the
// sets that `impactfit fit` writes share one format, so `predict --coeffs`
// reads either. Layout (schema "impactfit.coefficients", version 1):
//   { "schema", "schema_version", "source",
//     "coefficients": [ { name, law, equation, unit, published, value, fitted,
//                         std_error, ci95: [lo, hi], bootstrap_ci95, cases,
//                         identifiable, reason?, termination? }, ... 18 ],
//     "constants": [ { name: k_p | n_cr | u_m, value, unit } ],
//     "validity": { Fr0_max, alpha0_min_deg, L_over_h0_min, D_over_h0_max,
//                   envelope: { h0_m, alpha0_deg, n0, u0_m_per_s, L_m: [lo, hi] } } }
// Unknown keys are kept out of the way (ignored); missing required keys are
// errors naming the file and the JSON path.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "impactfit/fit/coefficients.h"

namespace impactfit::data {

// Everything a file says about one coefficient beyond its value.
struct CoefficientRecord {
  std::string name, law, equation, unit;
  double published = 0;
  std::optional<double> value;  // absent when not identifiable
  bool fitted = false;
  std::optional<double> std_error;
  std::optional<std::pair<double, double>> ci95;
  std::optional<std::pair<double, double>> bootstrap_ci95;
  std::optional<int> cases;
  bool identifiable = true;
  std::string reason;       // why not identifiable
  std::string termination;  // Ceres termination of the fit that produced it
};

// One law's fit, as `fit -o` writes it (key "laws", absent in the published
// file): its cases, solver outcome, noise level and the correlation matrix
// of its coefficients (rows/columns in `coefficients` order; null entries
// where a coefficient has no estimate).
struct LawRecord {
  std::string law;
  int cases = 0, dof = 0;
  std::string termination;
  double sigma = 0;
  bool whitened = false;
  std::vector<std::string> coefficients;
  std::vector<std::vector<double>> correlation;  // NaN where null; empty when unavailable
};

struct CoefficientFile {
  fit::CoefficientSet set;                 // values (NaN where no value)
  std::vector<CoefficientRecord> records;  // in fit::Coef order
  std::vector<LawRecord> laws;             // empty for the published set
};

// Reads and checks a coefficient file. Throws InputError naming the file and
// the offending key. Every coefficient must have a finite value unless
// `allow_missing_values` (then it stays NaN in `set`).
CoefficientFile ReadCoefficientFile(const std::filesystem::path& path,
                                    bool allow_missing_values = false);

// Writes atomically (temporary name, then rename).
void WriteCoefficientFile(const std::filesystem::path& path, const CoefficientFile& file);

}  // namespace impactfit::data
