#include "impactfit/fit/validity.h"

#include <gtest/gtest.h>

#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/paths.h"

namespace impactfit::fit {
namespace {

ValidityDomain Domain() {
  return data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set.domain;
}

ImpactCase Case(double h0, double alpha0, double u0, double n0, double L, double D) {
  ImpactCase c;
  c.h0_m = h0;
  c.alpha0_deg = alpha0;
  c.u0_m_per_s = u0;
  c.n0 = n0;
  c.L_m = L;
  c.D_m = D;
  return c;
}

const ValidityCondition& Find(const ValidityReport& r, const std::string& name) {
  for (const auto& c : r.conditions)
    if (c.name == name) return c;
  throw std::runtime_error("no condition " + name);
}

TEST(Validity, ReferenceCaseIsInside) {
  const auto r = CheckValidity(Case(3, 60, 8, 0.45, 60, 0.2), Domain());
  EXPECT_FALSE(r.AnyFail());
  EXPECT_FALSE(r.AnyUnknown());
  EXPECT_NEAR(Find(r, "Fr0").value, 1.474670, 1e-6);
  EXPECT_NEAR(Find(r, "L/h0").value, 20.0, 1e-12);
  EXPECT_NEAR(Find(r, "D/h0").value, 0.2 / 3, 1e-12);
}

TEST(Validity, EachConditionCanFail) {
  // Fr0 = 12/sqrt(9.81*1.5) = 3.13 > 3 (and h0 below the envelope).
  auto r = CheckValidity(Case(1.5, 60, 12, 0.45, 60, 0.05), Domain());
  EXPECT_EQ(Find(r, "Fr0").status, ConditionStatus::kFail);
  EXPECT_EQ(Find(r, "envelope h0").status, ConditionStatus::kFail);
  r = CheckValidity(Case(3, 30, 8, 0.45, 60, 0.2), Domain());
  EXPECT_EQ(Find(r, "alpha0").status, ConditionStatus::kFail);
  EXPECT_EQ(Find(r, "envelope alpha0").status, ConditionStatus::kFail);
  r = CheckValidity(Case(3, 60, 8, 0.45, 45, 0.2), Domain());
  EXPECT_EQ(Find(r, "L/h0").status, ConditionStatus::kFail);
  EXPECT_EQ(Find(r, "envelope L").status, ConditionStatus::kPass);
  r = CheckValidity(Case(3, 60, 8, 0.60, 60, 0.3), Domain());
  EXPECT_EQ(Find(r, "D/h0").status, ConditionStatus::kFail);
  EXPECT_EQ(Find(r, "envelope n0").status, ConditionStatus::kFail);
  r = CheckValidity(Case(3, 60, 13, 0.45, 60, 0.2), Domain());
  EXPECT_EQ(Find(r, "envelope u0").status, ConditionStatus::kFail);
  EXPECT_TRUE(r.AnyFail());
}

TEST(Validity, MissingInputsAreUnknownNotPassed) {
  ImpactCase c = Case(3, 60, 8, 0.45, 60, 0.2);
  c.L_m.reset();
  c.D_m.reset();
  const auto r = CheckValidity(c, Domain());
  EXPECT_EQ(Find(r, "L/h0").status, ConditionStatus::kUnknown);
  EXPECT_EQ(Find(r, "D/h0").status, ConditionStatus::kUnknown);
  EXPECT_EQ(Find(r, "envelope L").status, ConditionStatus::kUnknown);
  EXPECT_TRUE(r.AnyUnknown());
  EXPECT_FALSE(r.AnyFail());
}

}  // namespace
}  // namespace impactfit::fit
