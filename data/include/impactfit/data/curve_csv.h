// Predicted force-time curves for design, written atomically (or to standard
// output as "-"), in three formats:
// - csv: t_s, force_kN_per_m, [f_lo_kN_per_m, f_hi_kN_per_m,] contact_height_m,
//   resultant_height_m, overturning_moment_kNm_per_m (the first two columns
//   always; the design columns when given);
// - abaqus: an input-file fragment with one *AMPLITUDE, DEFINITION=TABULAR per
//   series (IMPACT_FORCE, and IMPACT_FORCE_LO / _HI with a band), four
//   (time, value) pairs per data line, values in kN/m;
// - opensees: a Tcl file with `timeSeries Path` commands reading the times and
//   the values from text files beside it (PATH_time.txt, PATH_force.txt, and
//   PATH_force_lo.txt / _hi.txt with a band), one number per line.
// Every value is written as the shortest decimal that reads back exactly.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "impactfit/fit/loading_function.h"

namespace impactfit::data {

enum class CurveFormat { kCsv, kAbaqus, kOpenSees };

struct DesignCurve {
  const fit::Curve* curve = nullptr;
  const std::vector<double>* f_lo = nullptr;  // optional band
  const std::vector<double>* f_hi = nullptr;
  const std::vector<double>* contact_height_m = nullptr;  // optional design channels
  const std::vector<double>* moment_kNm_per_m = nullptr;
  std::string title;  // a comment line (case, coefficients)
};

// `path` "-" writes to standard output (csv and abaqus only). Returns the
// files written.
std::vector<std::filesystem::path> WriteDesignCurve(const std::filesystem::path& path,
                                                    CurveFormat format, const DesignCurve& c);

}  // namespace impactfit::data
