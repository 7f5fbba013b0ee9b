// The per-case chain (extract + Eq. 7 fit) on a noiseless curve of the
// loading function itself, where every feature has a known true value.
#include "impactfit/fit/extract_case.h"

#include <gtest/gtest.h>

#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/paths.h"

namespace impactfit::fit {
namespace {

ImpactRecord RecordOf(const LoadingFunction& lf, double u_m, bool with_height) {
  ImpactRecord r;
  r.id = "synthetic";
  r.source = "synthetic";
  r.impact = lf.impact_case();
  r.u_m_m_per_s = u_m;
  Curve c;
  lf.Sample(8.0, 1e-3, &c);
  r.t_s = c.t_s;
  r.f_kN_per_m = c.force_kN_per_m;
  if (with_height)
    for (double t : c.t_s) r.h_m.push_back(lf.ContactHeightAt_m(t));
  r.came_to_rest = true;
  return r;
}

TEST(ExtractCase, NoiselessCurveGivesItsOwnTerms) {
  const CoefficientSet set = data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set;
  ImpactCase c;
  c.h0_m = 3;
  c.alpha0_deg = 60;
  c.u0_m_per_s = 8;
  c.n0 = 0.45;
  const LoadingFunction lf(c, set);
  const CaseFeatures f = ExtractCaseFeatures(RecordOf(lf, set.material.u_m_m_per_s, true));
  const auto& p = lf.terms();
  EXPECT_NEAR(f.period_s.value, p.period_s, 1e-3 * p.period_s);
  EXPECT_NEAR(f.h_res_star.value, p.h_res_star, 2e-3);
  EXPECT_NEAR(f.f_res_kN_per_m.value, lf.ResidualForce_kN_per_m(),
              2e-3 * lf.ResidualForce_kN_per_m());
  EXPECT_NEAR(f.b.value, p.b, 0.02 * p.b);
  ASSERT_TRUE(f.c1.usable()) << f.c1.note;
  ASSERT_TRUE(f.c2.usable()) << f.c2.note;
  // The Eq. 7 fit holds the measured first-peak time, which for the loading
  // function is not t_p* T (h* still grows while cos^2 falls), so c1 and c2
  // are recovered only approximately: within 10 %.
  EXPECT_NEAR(f.c1.value, p.c1, 0.10 * p.c1) << "t_p measured " << f.t_p_s.value
                                              << " vs t_p* T " << p.t_p_star * p.period_s;
  EXPECT_NEAR(f.c2.value, p.c2, 0.10 * p.c2);
}

TEST(ExtractCase, NoHeightChannelLeavesC1C2MissingWithReason) {
  const CoefficientSet set = data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set;
  ImpactCase c;
  c.h0_m = 3;
  c.alpha0_deg = 90;
  c.u0_m_per_s = 8;
  c.n0 = 0.45;
  const LoadingFunction lf(c, set);
  const CaseFeatures f = ExtractCaseFeatures(RecordOf(lf, set.material.u_m_m_per_s, false));
  EXPECT_FALSE(f.c1.usable());
  EXPECT_NE(f.c1.note.find("h_res*"), std::string::npos) << f.c1.note;
  EXPECT_TRUE(f.period_s.usable());
}

// A record made with the per-t_bar contact height: extraction for that form
// gives b = beta t_bar (Eq. 2's t_bar, no T in it), which is the law's b.
TEST(ExtractCase, PerTBarRecordGivesBetaTimesTBar) {
  const CoefficientSet set = data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set;
  ImpactCase c;
  c.h0_m = 3;
  c.alpha0_deg = 60;
  c.u0_m_per_s = 8;
  c.n0 = 0.45;
  const LoadingFunction lf(c, set, ContactHeightShape::kPerTBar);
  const auto& p = lf.terms();
  ASSERT_GT(p.h_res_star, 1.0);
  FeatureExtractionOptions options;
  options.contact_height_shape = ContactHeightShape::kPerTBar;
  const CaseFeatures f =
      ExtractCaseFeatures(RecordOf(lf, set.material.u_m_m_per_s, true), options);
  ASSERT_TRUE(f.growth_rate_per_s.usable()) << f.growth_rate_per_s.note;
  ASSERT_TRUE(f.b.usable()) << f.b.note;
  // Closed form: h = h_res - (h_res - h0) exp(-(b/t_bar)(t - t_bar)), so the
  // growth rate is beta = b/t_bar and b = beta t_bar.
  EXPECT_DOUBLE_EQ(f.b.value, f.growth_rate_per_s.value * c.TBar_s());
  EXPECT_NEAR(f.growth_rate_per_s.value, p.b / c.TBar_s(), 0.02 * p.b / c.TBar_s());
  EXPECT_NEAR(f.b.value, p.b, 0.02 * p.b);
  EXPECT_NE(f.b.note.find("beta t_bar"), std::string::npos) << f.b.note;
  // The same record read in the default form: b = beta T instead.
  const CaseFeatures g = ExtractCaseFeatures(RecordOf(lf, set.material.u_m_m_per_s, true));
  ASSERT_TRUE(g.b.usable()) << g.b.note;
  EXPECT_NEAR(g.b.value, g.growth_rate_per_s.value * g.period_s.value, 1e-9 * g.b.value);
}

TEST(ExtractCase, PerTBarLeavesBMissingAtAlpha90) {
  const CoefficientSet set = data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set;
  ImpactCase c;
  c.h0_m = 3;
  c.alpha0_deg = 90;
  c.u0_m_per_s = 8;
  c.n0 = 0.45;
  const LoadingFunction lf(c, set);  // the record: any form (t_bar = 0)
  FeatureExtractionOptions options;
  options.contact_height_shape = ContactHeightShape::kPerTBar;
  const CaseFeatures f =
      ExtractCaseFeatures(RecordOf(lf, set.material.u_m_m_per_s, true), options, {}, &set);
  EXPECT_EQ(f.b.quality, Quality::kMissing);
  EXPECT_NE(f.b.note.find("alpha0 = 90"), std::string::npos) << f.b.note;
  EXPECT_TRUE(f.period_s.usable()) << f.period_s.note;
  EXPECT_TRUE(f.c1.usable()) << f.c1.note;
}

}  // namespace
}  // namespace impactfit::fit
