// Tests of the loading function (fit/loading_function.h) against values
// derived by hand from the paper's equations, and its properties and hard
// cases (docs/model.md §9). Coefficients come from data/coefficients/published.json.
#include "impactfit/fit/loading_function.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>

#include "impactfit/core/error.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/paths.h"

namespace impactfit::fit {
namespace {

CoefficientSet Published() {
  return data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set;
}

ImpactCase Case(double h0, double alpha0, double u0, double n0) {
  ImpactCase c;
  c.h0_m = h0;
  c.alpha0_deg = alpha0;
  c.u0_m_per_s = u0;
  c.n0 = n0;
  return c;
}

ImpactCase T01() { return Case(3, 60, 8, 0.45); }

// Golden values for T01 (h0 = 3 m, alpha0 = 60 deg, u0 = 8 m/s, n0 = 0.45),
// worked by hand from the paper with g = 9.81, rho_s = 2600, u_m = 160, k_p = 3.85:
//   Fr0   = 8/sqrt(9.81*3) = 8/5.424942 = 1.474670                     (Eq. 4)
//   t_bar = 3/(8 tan 60) = 3/13.856406 = 0.2165064 s                   (Eq. 2)
//   u_r   = 0.194*160*1.474670^-0.5 = 31.04*0.8234840 = 25.56079 m/s   (Eq. 20)
//   T     = 2*3/25.56079 = 0.2347345 s                                 (Eq. 6)
//   h_res*^2 = 1.474670^2 + (0.015*60 - 0.44) = 2.174653 + 0.46 = 2.634653,
//   h_res* = 1.623161, h_res = 4.869483 m                              (Eqs. 13-14)
//   k_res* = 1 + 2.85*1.474670^-2.5 = 1 + 2.85/2.641135 = 2.079214     (Eq. 15)
//   f_res = 2.079214*2.634653*(0.5*1430*9.81*9 = 63127.35 N/m) = 345.812 kN/m (Eq. 8)
TEST(LoadingFunction, T01GoldenValues) {
  const LoadingFunction lf(T01(), Published());
  const auto& t = lf.terms();
  EXPECT_NEAR(t.fr0, 1.474670, 1e-6);
  EXPECT_NEAR(T01().TBar_s(), 0.2165064, 1e-7);
  EXPECT_NEAR(t.u_r_m_per_s, 25.56079, 1e-5);
  EXPECT_NEAR(t.period_s, 0.2347345, 1e-7);
  EXPECT_NEAR(t.h_res_star, 1.623161, 1e-6);
  EXPECT_NEAR(t.h_res_star * 3.0, 4.869483, 1e-6);
  EXPECT_NEAR(t.k_res_star, 2.079214, 1e-6);
  EXPECT_NEAR(lf.ResidualForce_kN_per_m(), 345.812, 1e-3);
  // c_n = 3.5*(0.45 - 0.416) + 0.3 = 0.419; t_p* T = 0.419*0.2165064 = 0.0907162 s.
  EXPECT_NEAR(t.c_n, 0.419, 1e-12);
  EXPECT_NEAR(t.t_p_star * t.period_s, 0.0907162, 1e-7);
  // c1 = 1.3 e^-1.474670 + (-0.0026*60 + 0.55) = 0.297510 + 0.394 = 0.691510
  // c2 = 0.72*1.474670 + (0.009*60 - 0.257) = 1.061762 + 0.283 = 1.344762
  EXPECT_NEAR(t.c1, 0.691510, 1e-6);
  EXPECT_NEAR(t.c2, 1.344762, 1e-6);
}

TEST(LoadingFunction, ZeroAtTimeZeroForInclinedFronts) {
  for (double alpha0 : {40.0, 60.0, 80.0, 89.0}) {
    const LoadingFunction lf(Case(3, alpha0, 8, 0.45), Published());
    EXPECT_EQ(lf.ForceAt_kN_per_m(0.0), 0.0) << "alpha0 = " << alpha0;
    EXPECT_GT(lf.ForceAt_kN_per_m(0.01), 0.0) << "alpha0 = " << alpha0;
  }
}

TEST(LoadingFunction, TendsToResidualForce) {
  for (double u0 : {2.0, 4.0, 8.0, 12.0}) {
    const LoadingFunction lf(Case(3, 60, u0, 0.45), Published());
    const double f_res = lf.ResidualForce_kN_per_m();
    EXPECT_NEAR(lf.ForceAt_kN_per_m(200.0), f_res, 1e-9 * f_res) << "u0 = " << u0;
    // Default end time: xi <= 1e-3 and the h* growth term exp(-b tau) <= 1e-3,
    // one of them exactly (t_end is the larger of the two times).
    const auto& p = lf.terms();
    const double ts = lf.SettleTime_s() / p.period_s;
    const double xi = DecayXi(ts, p);
    const double growth = std::exp(-p.b * (ts - p.t_bar_star));
    EXPECT_LE(xi, 1e-3 * (1 + 1e-9)) << "u0 = " << u0;
    if (p.h_res_star > 1) {
      EXPECT_LE(growth, 1e-3 * (1 + 1e-9)) << "u0 = " << u0;
    }
    const double rise_end = p.h_res_star * p.t_bar_star;  // h_res* < 1: end of the rise
    if (p.h_res_star > 1 || std::abs(ts - rise_end) > 1e-12 * ts) {
      EXPECT_NEAR(std::max(xi, p.h_res_star > 1 ? growth : 0.0), 1e-3, 1e-9) << "u0 = " << u0;
    }
  }
}

TEST(LoadingFunction, ContinuousAtTBar) {
  for (const auto shape : {ContactHeightShape::kExponential, ContactHeightShape::kHyperbolic}) {
    const LoadingFunction lf(T01(), Published(), shape);
    const double tb = T01().TBar_s();
    const double eps = 1e-9;
    EXPECT_NEAR(lf.ContactHeightAt_m(tb - eps), 3.0, 1e-6);
    EXPECT_NEAR(lf.ContactHeightAt_m(tb + eps), 3.0, 1e-6);
    EXPECT_NEAR(lf.ForceAt_kN_per_m(tb - eps), lf.ForceAt_kN_per_m(tb + eps), 1e-4);
    // Both shapes tend to h_res.
    EXPECT_NEAR(lf.ContactHeightAt_m(1e4), 3.0 * lf.terms().h_res_star, 1e-3);
  }
}

TEST(LoadingFunction, KresContinuousAtBreakpoints) {
  const CoefficientSet c = Published();
  const double k_p = c.material.k_p;
  const double brk = c[Coef::kKresBreak], ex = c[Coef::kKresExponent];
  for (double fr : {brk, 1.0}) {
    const double below = KresStar(std::nextafter(fr, 0.0), k_p, brk, ex);
    const double at = KresStar(fr, k_p, brk, ex);
    const double above = KresStar(std::nextafter(fr, 2.0), k_p, brk, ex);
    EXPECT_NEAR(below, k_p, 1e-12) << "Fr0 = " << fr;
    EXPECT_NEAR(at, k_p, 1e-12) << "Fr0 = " << fr;
    EXPECT_NEAR(above, k_p, 1e-12) << "Fr0 = " << fr;
  }
  // Through the whole function: u0 such that Fr0 = 0.41 and 1 (h0 = 3 m).
  for (double fr : {brk, 1.0}) {
    const double u0 = fr * std::sqrt(9.81 * 3.0);
    const LoadingFunction lo(Case(3, 60, u0 * (1 - 1e-12), 0.45), c);
    const LoadingFunction hi(Case(3, 60, u0 * (1 + 1e-12), 0.45), c);
    EXPECT_NEAR(lo.ResidualForce_kN_per_m(), hi.ResidualForce_kN_per_m(), 1e-6);
  }
}

TEST(LoadingFunction, VerticalFrontExactly90) {
  const LoadingFunction lf(Case(3, 90, 8, 0.45), Published());
  EXPECT_EQ(T01().TBar_s() > 0, true);
  EXPECT_EQ(Case(3, 90, 8, 0.45).TBar_s(), 0.0);
  EXPECT_EQ(lf.terms().t_bar_star, 0.0);
  EXPECT_EQ(lf.terms().t_p_star, 0.0);
  // h* starts at 1, cos^2(0) = 1, xi(0) = 1: f(0) = f_i*(0) * force scale,
  // f_i*(0) = Fr0 Fr_um/(1 - n0) = rho u0 u_m h0 / (1/2 rho g h0^2) * (1/2)/(1 - n0).
  const double f0 = lf.ForceAt_kN_per_m(0.0);
  const double scale = Case(3, 90, 8, 0.45).ForceScale_N_per_m() / 1000;
  EXPECT_NEAR(f0, lf.terms().inertial_prefactor * scale, 1e-9);
  EXPECT_TRUE(std::isfinite(f0));
  EXPECT_GT(f0, 0.0);
}

TEST(LoadingFunction, NearlyVerticalAgreesWithVertical) {
  const LoadingFunction v(Case(3, 90, 8, 0.45), Published());
  const LoadingFunction nv(Case(3, 89.999, 8, 0.45), Published());
  Curve a, b;
  v.Sample(3.0, 1e-3, &a);
  nv.Sample(3.0, 1e-3, &b);
  const double fp = v.Summarize(a).f_p_kN_per_m;
  // f(0) is discontinuous in alpha0 (0 for any inclined front, f_i*(0) at 90);
  // from the first step on the curves agree.
  double worst = 0;
  for (std::size_t i = 1; i < a.t_s.size(); ++i)
    worst = std::max(worst, std::abs(a.force_kN_per_m[i] - b.force_kN_per_m[i]));
  EXPECT_LT(worst, 1e-3 * fp);
}

TEST(LoadingFunction, VanishingVelocityStaysFinite) {
  const CoefficientSet c = Published();
  const LoadingFunction lf(Case(3, 60, 1e-6, 0.45), c);
  EXPECT_TRUE(std::isfinite(lf.terms().period_s));
  EXPECT_GT(lf.terms().period_s, 0.0);
  Curve curve;
  lf.Sample(5.0, 1e-3, &curve);
  for (double f : curve.force_kN_per_m) ASSERT_TRUE(std::isfinite(f));
  const PredictionSummary s = lf.Summarize(curve);
  EXPECT_TRUE(std::isfinite(s.f_p_kN_per_m));
  EXPECT_TRUE(std::isfinite(s.impulse_kNs_per_m));
  // The default end time (t_bar ~ 1.7e6 s) needs too many samples: a clear error.
  try {
    CurveSampleCount(lf.SettleTime_s(), 1e-3);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("samples"), std::string::npos);
  }
}

TEST(LoadingFunction, UndefinedResidualHeightIsAClearError) {
  // alpha0 = 20: a1 = 0.3 - 0.44 = -0.14; u0 = 1: Fr0^2 = 0.034 -> negative.
  try {
    LoadingFunction lf(Case(3, 20, 1, 0.45), Published());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("Fr0^2 + a1"), std::string::npos) << m;
    EXPECT_NE(m.find("alpha0 = 20"), std::string::npos) << m;
    EXPECT_NE(m.find("u0 = 1"), std::string::npos) << m;
  }
}

TEST(LoadingFunction, ResidualHeightBelowFlowHeight) {
  // alpha0 = 40, u0 = 2, h0 = 3: h_res*^2 = 0.1359 + 0.16 = 0.2959, h_res* = 0.544.
  const LoadingFunction lf(Case(3, 40, 2, 0.45), Published());
  const double hr = lf.terms().h_res_star;
  ASSERT_LT(hr, 1.0);
  EXPECT_NEAR(hr, std::sqrt(4.0 / (9.81 * 3) + 0.16), 1e-12);
  const double tb = Case(3, 40, 2, 0.45).TBar_s();
  EXPECT_NEAR(lf.ContactHeightAt_m(0.5 * hr * tb), 0.5 * hr * 3.0, 1e-9);  // linear rise
  EXPECT_NEAR(lf.ContactHeightAt_m(hr * tb * 1.0001), hr * 3.0, 1e-12);    // then constant
  EXPECT_NEAR(lf.ContactHeightAt_m(10 * tb), hr * 3.0, 1e-12);
}

TEST(LoadingFunction, AutodiffFiniteAtTimeZeroWithSmallC1) {
  // c1 < 1 at t* = 0: d(t*^c1)/dt* is infinite; xi must stay finite with
  // finite derivatives with respect to both c1 and c2.
  using J = ceres::Jet<double, 2>;
  LoadingTerms<J> p;
  p.c1 = J(0.5, 0);
  p.c2 = J(1.3, 1);
  const J xi0 = DecayXi(J(0.0), p);
  EXPECT_EQ(xi0.a, 1.0);
  EXPECT_TRUE(xi0.v.allFinite());
  EXPECT_EQ(xi0.v.norm(), 0.0);
  const J xi = DecayXi(J(0.25), p);
  EXPECT_NEAR(xi.a, std::exp(-1.3 * std::sqrt(0.25)), 1e-15);
  // d xi/d c2 = -t^c1 xi; d xi/d c1 = -c2 t^c1 ln t xi.
  EXPECT_NEAR(xi.v[1], -0.5 * xi.a, 1e-14);
  EXPECT_NEAR(xi.v[0], -1.3 * 0.5 * std::log(0.25) * xi.a, 1e-14);
}

TEST(LoadingFunction, AutodiffFiniteWhereXiUnderflows) {
  // A fit trying large c1 (seen: c1 = 1111, c2 = 1642 while fitting a DEM
  // record) makes pow(t*, c1) overflow late in the record: xi = 0 there and
  // its derivatives must be 0, not 0 * inf = NaN.
  using J = ceres::Jet<double, 2>;
  LoadingTerms<J> p;
  p.c1 = J(1111.5, 0);
  p.c2 = J(1642.1, 1);
  for (const double t : {0.5, 1.0, 1.001, 2.0, 100.0}) {
    const J xi = DecayXi(t, p);
    EXPECT_TRUE(std::isfinite(xi.a)) << t;
    EXPECT_TRUE(xi.v.allFinite()) << t;
    EXPECT_NEAR(xi.a, std::exp(-1642.1 * std::pow(t, 1111.5)), 1e-300) << t;
  }
  // Just below the cut-off the value and derivatives are the exact ones.
  LoadingTerms<J> q;
  q.c1 = J(2.0, 0);
  q.c2 = J(1.0, 1);
  const double t = 4.0;  // c2 t^c1 = 16: xi = e^-16
  const J xi = DecayXi(t, q);
  EXPECT_NEAR(xi.a, std::exp(-16.0), 1e-20);
  EXPECT_NEAR(xi.v[1], -16.0 * xi.a, 1e-18);
  EXPECT_NEAR(xi.v[0], -16.0 * std::log(4.0) * xi.a, 1e-18);
}

TEST(LoadingFunction, TrapezoidImpulseConverges) {
  const LoadingFunction lf(T01(), Published());
  Curve coarse, fine;
  lf.Sample(2.0, 1e-3, &coarse);
  lf.Sample(2.0, 1e-5, &fine);
  const double a = lf.Summarize(coarse).impulse_kNs_per_m;
  const double b = lf.Summarize(fine).impulse_kNs_per_m;
  EXPECT_NEAR(a, b, 1e-4 * b);
}

TEST(ImpactCase, ValidateNamesEveryField) {
  ImpactCase c = Case(-1, 95, 0, 1.2);
  c.L_m = -5;
  const auto v = c.Validate();
  ASSERT_EQ(v.size(), 5u);
  EXPECT_NE(v[0].find("h0 = -1"), std::string::npos);
  EXPECT_NE(v[1].find("alpha0 = 95; must be in (0, 90]"), std::string::npos);
  EXPECT_NE(v[2].find("u0 = 0"), std::string::npos);
  EXPECT_NE(v[3].find("n0 = 1.2; must be in (0, 1)"), std::string::npos);
  EXPECT_NE(v[4].find("L = -5"), std::string::npos);
  EXPECT_TRUE(T01().Validate().empty());
  ImpactCase nan = T01();
  nan.h0_m = std::nan("");
  EXPECT_EQ(nan.Validate().size(), 1u);
}

}  // namespace
}  // namespace impactfit::fit

namespace impactfit::fit {
namespace {

// The fast sampled path (recurrences + vector exp/log) against the templated
// per-point ForceStar, over long curves (many re-anchoring periods) and both
// contact-height regimes and shapes.
TEST(LoadingFunction, SampledCurveMatchesPointwiseEvaluation) {
  const CoefficientSet c = Published();
  for (const auto& ic : {T01(), Case(3, 90, 8, 0.45), Case(3, 40, 2, 0.45), Case(5, 80, 12, 0.5)}) {
    for (const auto shape : {ContactHeightShape::kExponential, ContactHeightShape::kHyperbolic}) {
      const LoadingFunction lf(ic, c, shape);
      Curve curve;
      lf.Sample(10.0, 1e-3, &curve);
      const double scale = lf.Summarize(curve).f_p_kN_per_m;
      double worst = 0;
      for (std::size_t i = 0; i < curve.t_s.size(); ++i) {
        EXPECT_EQ(curve.t_s[i], static_cast<double>(i) * 1e-3);
        worst = std::max(worst, std::abs(curve.force_kN_per_m[i] - lf.ForceAt_kN_per_m(curve.t_s[i])));
      }
      EXPECT_LT(worst, 1e-12 * scale) << "alpha0 = " << ic.alpha0_deg << " u0 = " << ic.u0_m_per_s;
    }
  }
}

// The per-t_bar form of Eq. 17 (ContactHeightShape::kPerTBar):
//   h = h0 [h_res* - (h_res* - 1) exp(-b (t/t_bar - 1))]  for t >= t_bar,
// b a rate per unit t_bar, so T drops out of the growth.
TEST(LoadingFunctionPerTBar, ContinuousAtTBarAndTendsToHres) {
  const LoadingFunction lf(T01(), Published(), ContactHeightShape::kPerTBar);
  ASSERT_GT(lf.terms().h_res_star, 1.0);
  const double tb = T01().TBar_s();
  const double eps = 1e-9;
  EXPECT_NEAR(lf.ContactHeightAt_m(tb - eps), 3.0, 1e-6);
  EXPECT_NEAR(lf.ContactHeightAt_m(tb + eps), 3.0, 1e-6);
  EXPECT_EQ(lf.ContactHeightAt_m(tb), 3.0);
  EXPECT_NEAR(lf.ForceAt_kN_per_m(tb - eps), lf.ForceAt_kN_per_m(tb + eps), 1e-4);
  EXPECT_NEAR(lf.ContactHeightAt_m(1e4), 3.0 * lf.terms().h_res_star, 1e-9);
  // Monotone growth past t_bar.
  double last = 3.0;
  for (double t = tb; t < 20 * tb; t += 0.01) {
    const double h = lf.ContactHeightAt_m(t);
    EXPECT_GE(h, last - 1e-12) << t;
    last = h;
  }
}

TEST(LoadingFunctionPerTBar, MatchesClosedFormInPhysicalTime) {
  for (const auto& ic : {T01(), Case(3, 75, 8, 0.45), Case(5, 80, 12, 0.5)}) {
    const LoadingFunction lf(ic, Published(), ContactHeightShape::kPerTBar);
    const double h_res = lf.terms().h_res_star, b = lf.terms().b, tb = ic.TBar_s();
    ASSERT_GT(h_res, 1.0);
    // b is the published law's value (Eqs. 18-19), whatever the form.
    EXPECT_EQ(b, LoadingFunction(ic, Published()).terms().b);
    for (const double k : {1.0, 1.5, 2.0, 4.0, 10.0}) {
      const double t = k * tb;
      const double closed = ic.h0_m * (h_res - (h_res - 1.0) * std::exp(-b * (k - 1.0)));
      EXPECT_NEAR(lf.ContactHeightAt_m(t), closed, 1e-12 * closed) << "t/t_bar = " << k;
    }
    // The rise before t_bar is the linear one of every form.
    EXPECT_NEAR(lf.ContactHeightAt_m(0.5 * tb), 0.5 * ic.h0_m, 1e-12);
  }
}

TEST(LoadingFunctionPerTBar, JetDerivativeMatchesClosedForm) {
  using J = ceres::Jet<double, 1>;
  const LoadingFunction lf(T01(), Published(), ContactHeightShape::kPerTBar);
  const auto& p = lf.terms();
  LoadingTerms<J> q;
  q.t_bar_star = J(p.t_bar_star);
  q.h_res_star = J(p.h_res_star);
  q.b = J(p.b, 0);  // d/db
  q.shape = ContactHeightShape::kPerTBar;
  const double ts = 3.0 * p.t_bar_star;
  const J h = ContactHeightStar(ts, q);
  const double e = std::exp(-p.b * (ts / p.t_bar_star - 1.0));
  EXPECT_NEAR(h.a, p.h_res_star - (p.h_res_star - 1.0) * e, 1e-14);
  EXPECT_NEAR(h.v[0], (p.h_res_star - 1.0) * (ts / p.t_bar_star - 1.0) * e, 1e-12);
}

TEST(LoadingFunctionPerTBar, SampledCurveMatchesPointwiseAndSettles) {
  const CoefficientSet c = Published();
  for (const auto& ic : {T01(), Case(3, 40, 2, 0.45), Case(5, 80, 12, 0.5)}) {
    const LoadingFunction lf(ic, c, ContactHeightShape::kPerTBar);
    Curve curve;
    lf.Sample(10.0, 1e-3, &curve);
    const double scale = lf.Summarize(curve).f_p_kN_per_m;
    double worst = 0;
    for (std::size_t i = 0; i < curve.t_s.size(); ++i)
      worst = std::max(worst, std::abs(curve.force_kN_per_m[i] - lf.ForceAt_kN_per_m(curve.t_s[i])));
    EXPECT_LT(worst, 1e-12 * scale) << "alpha0 = " << ic.alpha0_deg << " u0 = " << ic.u0_m_per_s;
    const auto& p = lf.terms();
    if (p.h_res_star > 1.0) {
      const double ts = lf.SettleTime_s() / p.period_s;
      EXPECT_LE(std::exp(-p.b * (ts / p.t_bar_star - 1.0)), 1e-3 * (1 + 1e-9));
    }
  }
}

TEST(LoadingFunctionPerTBar, UndefinedAtAlpha90) {
  const ImpactCase c = Case(3, 90, 8, 0.45);
  LoadingTerms<double> t;
  const CoefficientSet set = Published();
  EXPECT_EQ(ComputeTerms(c, set.data(), set.material, ContactHeightShape::kPerTBar, &t),
            TermsStatus::kTBarZero);
  try {
    const LoadingFunction lf(c, set, ContactHeightShape::kPerTBar);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("alpha0 = 90; must be in (0, 90) deg", 0), 0u) << m;
    EXPECT_NE(m.find("tbar"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  // The other forms stay defined there.
  EXPECT_NO_THROW(LoadingFunction(c, set, ContactHeightShape::kExponential));
  EXPECT_NO_THROW(LoadingFunction(c, set, ContactHeightShape::kHyperbolic));
}

TEST(LoadingFunctionPerTBar, DefaultShapeIsTheSets) {
  CoefficientSet set = Published();
  EXPECT_EQ(set.contact_height_shape, ContactHeightShape::kExponential);
  EXPECT_EQ(LoadingFunction(T01(), set).terms().shape, ContactHeightShape::kExponential);
  set.contact_height_shape = ContactHeightShape::kPerTBar;
  EXPECT_EQ(LoadingFunction(T01(), set).terms().shape, ContactHeightShape::kPerTBar);
  EXPECT_EQ(LoadingFunction(T01(), set, ContactHeightShape::kHyperbolic).terms().shape,
            ContactHeightShape::kHyperbolic);
  for (const auto shape : {ContactHeightShape::kExponential, ContactHeightShape::kHyperbolic,
                           ContactHeightShape::kPerTBar})
    EXPECT_EQ(ContactHeightShapeByName(ContactHeightShapeName(shape)), shape);
  EXPECT_FALSE(ContactHeightShapeByName("per_tbar").has_value());
}

}  // namespace
}  // namespace impactfit::fit
