// The validity domain of the loading function (paper §4.2).
//
// Each condition is reported with its value, its limit and a status; a
// condition whose input is missing (no L, no D) is "unknown", never silently
// passed. The paper's further assumption -- a dry mass with uniform velocity
// and porosity profiles -- cannot be checked from the inputs and is listed as
// an assumption.
#pragma once

#include <string>
#include <vector>

#include "impactfit/fit/coefficients.h"
#include "impactfit/fit/loading_function.h"

namespace impactfit::fit {

enum class ConditionStatus { kPass, kFail, kUnknown };
const char* ToString(ConditionStatus s);

struct ValidityCondition {
  std::string name;        // e.g. "Fr0", "L/h0", "envelope h0"
  std::string expression;  // e.g. "Fr0 < 3"
  double value = 0;        // NaN when unknown
  std::string limit;       // e.g. "< 3", "[2, 5] m"
  ConditionStatus status = ConditionStatus::kUnknown;
  std::string note;        // why unknown, or the unit
};

struct ValidityReport {
  std::vector<ValidityCondition> conditions;
  std::vector<std::string> assumptions;
  bool AnyFail() const;
  bool AnyUnknown() const;
};

ValidityReport CheckValidity(const ImpactCase& c, const ValidityDomain& domain);

}  // namespace impactfit::fit
