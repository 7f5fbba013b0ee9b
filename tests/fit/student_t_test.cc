#include "impactfit/fit/student_t.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "impactfit/core/error.h"

namespace impactfit::fit {
namespace {

// Critical values t(p, nu) of the printed tables (NIST/SEMATECH e-Handbook of
// Statistical Methods, §1.3.6.7.2, 3 decimals), to 15 digits: nu = 1 and 2 from
// the closed forms tan(pi (p - 1/2)) and (2p - 1)/sqrt(2p(1 - p)); the others
// checked by Simpson integration of the density (200000 panels, |F - p| <
// 2e-14); nu = 1e6 from the Cornish-Fisher expansion z + (z^3 + z)/(4 nu).
struct TableRow {
  double p, nu, t;
};
constexpr TableRow kTable[] = {
    {0.975, 1, 12.7062047361747}, {0.975, 2, 4.30265272974946}, {0.975, 3, 3.18244630528371},
    {0.975, 5, 2.57058183563631}, {0.975, 10, 2.22813885198627}, {0.975, 30, 2.04227245630124},
    {0.975, 100, 1.98397151852355}, {0.95, 3, 2.35336343480182},  {0.995, 1, 63.6567411628716},
    {0.995, 20, 2.84533970978611}, {0.9, 7, 1.41492392765049},    {0.975, 1e6, 1.95996635681},
};

TEST(StudentTTest, QuantileMatchesTableValues) {
  for (const TableRow& row : kTable) {
    EXPECT_NEAR(StudentTQuantile(row.p, row.nu), row.t, 1e-9 * row.t) << "p " << row.p << " nu " << row.nu;
    EXPECT_NEAR(StudentTQuantile(1 - row.p, row.nu), -row.t, 1e-9 * row.t);
  }
}

TEST(StudentTTest, CdfInvertsQuantileAndKnownClosedForms) {
  // nu = 1 is the Cauchy distribution: F(t) = 1/2 + atan(t)/pi.
  for (double t : {-3.0, -0.5, 0.0, 0.7, 10.0})
    EXPECT_NEAR(StudentTCdf(t, 1), 0.5 + std::atan(t) / 3.14159265358979323846, 1e-13);
  // nu = 2: F(t) = 1/2 + t / (2 sqrt(2 + t^2)).
  for (double t : {-2.0, 0.3, 4.0}) EXPECT_NEAR(StudentTCdf(t, 2), 0.5 + t / (2 * std::sqrt(2 + t * t)), 1e-13);
  for (double p : {0.6, 0.9, 0.975, 0.999}) EXPECT_NEAR(StudentTCdf(StudentTQuantile(p, 4.5), 4.5), p, 1e-12);
}

TEST(StudentTTest, IncompleteBetaKnownValues) {
  // Closed forms: I_x(1, 1) = x, I_x(a, 1) = x^a, I_x(1, b) = 1 - (1 - x)^b.
  EXPECT_NEAR(RegularizedIncompleteBeta(1, 1, 0.3), 0.3, 1e-14);
  EXPECT_NEAR(RegularizedIncompleteBeta(3.5, 1, 0.6), std::pow(0.6, 3.5), 1e-14);
  EXPECT_NEAR(RegularizedIncompleteBeta(1, 2.5, 0.4), 1 - std::pow(0.6, 2.5), 1e-14);
  EXPECT_DOUBLE_EQ(RegularizedIncompleteBeta(2, 3, 0), 0);
  EXPECT_DOUBLE_EQ(RegularizedIncompleteBeta(2, 3, 1), 1);
}

TEST(StudentTTest, RejectsBadInput) {
  EXPECT_THAT([] { StudentTQuantile(1.0, 3); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("probability = 1; must be in (0, 1)")));
  EXPECT_THAT([] { StudentTQuantile(0.9, 0); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("degrees of freedom = 0")));
  EXPECT_THROW(RegularizedIncompleteBeta(1, 1, 1.5), InputError);
}

}  // namespace
}  // namespace impactfit::fit
