#include "impactfit/fit/validity.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "impactfit/core/format.h"

namespace impactfit::fit {
namespace {

ConditionStatus Status(bool known, bool pass) {
  if (!known) return ConditionStatus::kUnknown;
  return pass ? ConditionStatus::kPass : ConditionStatus::kFail;
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

const char* ToString(ConditionStatus s) {
  switch (s) {
    case ConditionStatus::kPass:
      return "pass";
    case ConditionStatus::kFail:
      return "fail";
    case ConditionStatus::kUnknown:
      return "unknown";
  }
  return "unknown";
}

bool ValidityReport::AnyFail() const {
  for (const auto& c : conditions)
    if (c.status == ConditionStatus::kFail) return true;
  return false;
}

bool ValidityReport::AnyUnknown() const {
  for (const auto& c : conditions)
    if (c.status == ConditionStatus::kUnknown) return true;
  return false;
}

ValidityReport CheckValidity(const ImpactCase& c, const ValidityDomain& d) {
  ValidityReport r;
  const double fr0 = c.Froude();
  r.conditions.push_back({"Fr0", "Fr0 < " + FormatNumber(d.fr0_max, 6), fr0, "< " + FormatNumber(d.fr0_max, 6),
                          Status(true, fr0 < d.fr0_max), "Froude number u0/sqrt(g h0)"});
  r.conditions.push_back({"alpha0", "alpha0 >= " + FormatNumber(d.alpha0_min_deg, 6) + " deg", c.alpha0_deg,
                          ">= " + FormatNumber(d.alpha0_min_deg, 6) + " deg",
                          Status(true, c.alpha0_deg >= d.alpha0_min_deg), "front inclination"});
  {
    const bool known = c.L_m.has_value();
    const double v = known ? *c.L_m / c.h0_m : kNaN;
    // The paper writes L/h0 > 20, but its own reference Test 1 (L = 60 m,
    // h0 = 3 m) sits at exactly 20 and defines the plateau of Fig. 15b, so
    // the bound is taken as inclusive.
    r.conditions.push_back({"L/h0", "L/h0 >= " + FormatNumber(d.l_over_h0_min, 6), v,
                            ">= " + FormatNumber(d.l_over_h0_min, 6), Status(known, v >= d.l_over_h0_min),
                            known ? "mass length over flow height" : "not checked: give L"});
  }
  {
    const bool known = c.D_m.has_value();
    const double v = known ? *c.D_m / c.h0_m : kNaN;
    r.conditions.push_back({"D/h0", "D/h0 <= " + FormatNumber(d.d_over_h0_max, 6), v,
                            "<= " + FormatNumber(d.d_over_h0_max, 6), Status(known, v <= d.d_over_h0_max),
                            known ? "mean grain diameter over flow height"
                                  : "not checked: give D (mean grain diameter)"});
  }
  auto envelope = [&r](const char* name, double v, bool known, const Range& range,
                       const char* unit) {
    r.conditions.push_back({std::string("envelope ") + name,
                            FormatNumber(range.lo, 6) + " <= " + name + " <= " + FormatNumber(range.hi, 6), known ? v : kNaN,
                            "[" + FormatNumber(range.lo, 6) + ", " + FormatNumber(range.hi, 6) + "]" + unit,
                            Status(known, range.Contains(v)),
                            known ? "range of the data behind the fit"
                                  : std::string("not checked: give ") + name});
  };
  envelope("h0", c.h0_m, true, d.h0_m, " m");
  envelope("alpha0", c.alpha0_deg, true, d.alpha0_deg, " deg");
  envelope("n0", c.n0, true, d.n0, "");
  envelope("u0", c.u0_m_per_s, true, d.u0_m_per_s, " m/s");
  envelope("L", c.L_m.value_or(kNaN), c.L_m.has_value(), d.L_m, " m");
  r.assumptions.push_back("dry mass with uniform velocity and porosity profiles (not checkable "
                          "from the inputs)");
  return r;
}

}  // namespace impactfit::fit
