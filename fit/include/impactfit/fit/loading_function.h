// The impact loading function f(t) of a dry granular mass on a rigid wall
// (paper §4, Eqs. 1-24).
//
// Non-dimensional form (Eq. 7):
//   f*(t*) = f_i*(t*) xi(t*) + f_res* (1 - xi(t*)),
//   f* = f / (1/2 rho g h0^2)  (Eq. 5),  t* = t/T,  T = 2 h0/u_r  (Eq. 6),
//   rho = rho_s (1 - n0) the bulk density, Fr0 = u0/sqrt(g h0)  (Eq. 4).
// Residual part:  f_res* = k_res* h_res*^2  (Eq. 8, laws Eqs. 13-15).
// Inertial part (Eq. 9, prefactor as printed, see docs/model.md §7.1):
//   f_i* = 1/(1 - n0) Fr0 Fr_um h*(t*) {1 - sin^2[pi (t* - t_p*)]},
//   Fr_um = u_m/sqrt(g h0)  (Eq. 10, h read as h0: docs/model.md §7.2),
//   t_p* = c_n t_bar*  (Eq. 11), t_bar = h0/(u0 tan alpha0)  (Eq. 2).
// Decay: xi(t*) = exp(-c2 t*^c1)  (Eq. 12, laws Eqs. 21-24).
//
// Contact height h*(t*) = h/h0: Eq. 17 was lost in the text extraction; the
// default shape is OUR RECONSTRUCTION (docs/model.md §6):
//   h* = t*/t_bar*                                   for t* <  t_bar*,
//   h* = h_res* - (h_res* - 1) exp(-b (t* - t_bar*)) for t* >= t_bar*,
// continuous at t_bar* (h* = 1) and tending to h_res*. Two alternatives are
// selectable (ContactHeightShape, coefficients.h): the hyperbolic
// 1 + (h_res* - 1) b tau/(1 + b tau), and the per-t_bar form
//   h* = h_res* - (h_res* - 1) exp(-b (t*/t_bar* - 1))  for t* >= t_bar*,
// where b is a rate per unit t_bar (the reading DEM records favour for the
// published b law, docs/model.md §6); it is undefined at alpha0 = 90 deg
// (t_bar = 0), reported as a status. Where h_res* < 1 (the mass stops
// before its front flattens) h* rises linearly to h_res* and stays there.
//
// Hard cases handled here (each has a test):
// - alpha0 = 90 deg exactly: t_bar = t_p* = 0 (cos is taken as exactly 0, not
//   6e-17), so h* starts at 1 and f(0) = f_i*(0) > 0.
// - t* = 0 with c1 < 1: t*^c1 has an infinite derivative; xi is defined as 1
//   at t* <= 0 without calling pow, so autodiff stays finite.
// - Fr0^2 + a1 <= 0: h_res* is undefined; reported as a status, never NaN.
// - Fr0 -> 0: u_r -> infinity and T -> 0; every quantity stays finite for
//   Fr0 > 0 (Fr0 = 0 is rejected by input validation: u0 > 0).
#pragma once

#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "impactfit/fit/coefficients.h"
#include "impactfit/fit/laws.h"
#include "impactfit/core/error.h"

namespace impactfit::fit {

// Standard gravity used throughout [m/s^2].
inline constexpr double kStandardGravity_m_per_s2 = 9.81;

// The five inputs of the loading function plus the material density.
struct ImpactCase {
  double h0_m = 0;           // flow height
  double alpha0_deg = 0;     // front inclination from the horizontal, (0, 90]
  double u0_m_per_s = 0;     // impact velocity
  double n0 = 0;             // porosity, (0, 1)
  std::optional<double> L_m;  // mass length (only the validity domain uses it)
  std::optional<double> D_m;  // mean grain diameter (validity domain only)
  double rho_s_kg_per_m3 = 2600;  // grain density (paper Table 1, see docs/model.md §7.3)
  double g_m_per_s2 = kStandardGravity_m_per_s2;

  double BulkDensity() const { return rho_s_kg_per_m3 * (1.0 - n0); }
  double Froude() const { return u0_m_per_s / std::sqrt(g_m_per_s2 * h0_m); }
  // 1/2 rho g h0^2 [N/m], the force scale of Eq. 5.
  double ForceScale_N_per_m() const { return 0.5 * BulkDensity() * g_m_per_s2 * h0_m * h0_m; }
  // t_bar = h0/(u0 tan alpha0) (Eq. 2) [s], exactly 0 at alpha0 = 90.
  double TBar_s() const {
    if (alpha0_deg >= 90.0) return 0.0;
    const double a = alpha0_deg * std::numbers::pi / 180.0;
    return h0_m * std::cos(a) / (u0_m_per_s * std::sin(a));
  }
  // "field = value; must be ..." for each violated input rule.
  Violations Validate() const;
};

// kTBarZero: the per-t_bar contact height (ContactHeightShape::kPerTBar)
// at t_bar = 0 (alpha0 = 90 deg), where it is undefined.
enum class TermsStatus { kOk, kHresUndefined, kNonPositivePeriod, kNoDecay, kTBarZero };

// Every intermediate quantity of the function for one case.
template <typename T>
struct LoadingTerms {
  double fr0 = 0;        // Eq. 4
  double fr_um = 0;      // Eq. 10
  double psi0 = 0;       // n0 - n_cr
  T u_r_m_per_s{};       // Eq. 20
  T period_s{};          // T = 2 h0/u_r (Eq. 6)
  T t_bar_star{};        // t_bar/T
  T c_n{};               // Eq. 16
  T t_p_star{};          // Eq. 11
  T h_res_star_sq{};     // Eq. 13 squared
  T h_res_star{};        // Eq. 13
  T k_res_star{};        // Eq. 15
  T f_res_star{};        // Eq. 8
  T b{};                 // Eq. 18
  T c1{};                // Eq. 21
  T c2{};                // Eq. 23
  double inertial_prefactor = 0;  // 1/(1-n0) Fr0 Fr_um (Eq. 9)
  ContactHeightShape shape = ContactHeightShape::kExponential;
};

// Computes every term from the case, the coefficients (indexed by Coef) and
// the material constants. Returns the status instead of throwing, so it can
// run inside a Ceres cost functor.
template <typename T>
TermsStatus ComputeTerms(const ImpactCase& c, const T* coef, const MaterialConstants& m,
                         ContactHeightShape shape, LoadingTerms<T>* out) {
  using std::sqrt;
  LoadingTerms<T>& t = *out;
  const auto k = [coef](Coef id) -> const T& { return coef[Index(id)]; };
  t.shape = shape;
  t.fr0 = c.Froude();
  if (shape == ContactHeightShape::kPerTBar && !(c.TBar_s() > 0.0)) return TermsStatus::kTBarZero;
  const double u_m = m.UmAt(c.n0);
  t.fr_um = u_m / std::sqrt(c.g_m_per_s2 * c.h0_m);
  t.psi0 = c.n0 - m.n_cr;
  t.u_r_m_per_s = RarefactionVelocity(t.fr0, u_m, k(Coef::kUrCoeff), k(Coef::kUrExponent));
  if (!(t.u_r_m_per_s > 0.0)) return TermsStatus::kNonPositivePeriod;
  t.period_s = 2.0 * c.h0_m / t.u_r_m_per_s;
  t.t_bar_star = c.TBar_s() / t.period_s;
  t.c_n = Cn(t.psi0, k(Coef::kCnSlope), k(Coef::kCnIntercept));
  t.t_p_star = t.c_n * t.t_bar_star;
  t.h_res_star_sq = HresStarSquared(t.fr0, c.alpha0_deg, k(Coef::kA1Slope), k(Coef::kA1Intercept));
  if (!(t.h_res_star_sq > 0.0)) return TermsStatus::kHresUndefined;
  t.h_res_star = sqrt(t.h_res_star_sq);
  t.k_res_star = KresStar(t.fr0, m.k_p, k(Coef::kKresBreak), k(Coef::kKresExponent));
  t.f_res_star = t.k_res_star * t.h_res_star_sq;
  t.b = GrowthRateB(t.fr0, c.alpha0_deg, k(Coef::kBDecay), k(Coef::kA2Quad), k(Coef::kA2Lin),
                    k(Coef::kA2Const));
  t.c1 = DecayShapeC1(t.fr0, c.alpha0_deg, k(Coef::kC1Amp), k(Coef::kA3Slope),
                      k(Coef::kA3Intercept));
  t.c2 = DecaySpeedC2(t.fr0, c.alpha0_deg, k(Coef::kC2Slope), k(Coef::kA4Slope),
                      k(Coef::kA4Intercept));
  if (!(t.c1 > 0.0) || !(t.c2 > 0.0)) return TermsStatus::kNoDecay;
  t.inertial_prefactor = 1.0 / (1.0 - c.n0) * t.fr0 * t.fr_um;
  return TermsStatus::kOk;
}

// h*(t*) = h/h0, Eq. 17 (reconstructed, see the header essay).
// tau_exp = exp(-b (t* - t_bar*)) may be passed precomputed (fast curve path).
template <typename T, typename S>
T ContactHeightStar(const S& t_star, const LoadingTerms<T>& p) {
  using std::exp;
  if (p.h_res_star < 1.0) {
    // Linear rise to h_res* (reached at t* = h_res* t_bar*), then constant.
    if (t_star >= p.h_res_star * p.t_bar_star) return p.h_res_star;
    return t_star / p.t_bar_star;
  }
  if (t_star < p.t_bar_star) return t_star / p.t_bar_star;  // t_bar* > 0 here
  const T tau = t_star - p.t_bar_star;
  if (p.shape == ContactHeightShape::kHyperbolic) {
    const T bt = p.b * tau;
    return 1.0 + (p.h_res_star - 1.0) * bt / (1.0 + bt);
  }
  if (p.shape == ContactHeightShape::kPerTBar)  // b per unit t_bar; t_bar* > 0 (ComputeTerms)
    return p.h_res_star - (p.h_res_star - 1.0) * exp(-p.b * (t_star / p.t_bar_star - 1.0));
  return p.h_res_star - (p.h_res_star - 1.0) * exp(-p.b * tau);
}

// xi(t*) = exp(-c2 t*^c1) (Eq. 12), with xi = 1 at t* <= 0 (no pow(0, c1):
// its derivative is infinite for c1 < 1). Where c2 t*^c1 > e^7 (~1100), xi
// is below e^-1096 and underflows to 0; it is returned as an exact 0, since
// under ceres::Jet the derivative of exp(-c2 pow(t*, c1)) would there be
// 0 * inf = NaN (pow overflows first when a fit tries large c1).
template <typename T, typename S>
T DecayXi(const S& t_star, const LoadingTerms<T>& p) {
  using std::exp;
  using std::log;
  using std::pow;
  if (t_star <= 0.0) return T(1.0);
  if (p.c1 * log(t_star) + log(p.c2) > 7.0) return T(0.0);  // false for c2 <= 0 (NaN)
  return exp(-p.c2 * pow(t_star, p.c1));
}

// f*(t*) (Eq. 7).
template <typename T, typename S>
T ForceStar(const S& t_star, const LoadingTerms<T>& p) {
  using std::cos;
  const T h_star = ContactHeightStar(t_star, p);
  const T c = cos(std::numbers::pi * (t_star - p.t_p_star));  // 1 - sin^2 = cos^2
  const T f_i = p.inertial_prefactor * h_star * (c * c);
  const T xi = DecayXi(t_star, p);
  return f_i * xi + p.f_res_star * (1.0 - xi);
}

// A sampled curve: t_s[i] = i*dt, force in kN/m.
struct Curve {
  double dt_s = 0;
  std::vector<double> t_s;
  std::vector<double> force_kN_per_m;
};

// Summary of a predicted curve, the keys of `predict --json`.
struct PredictionSummary {
  double fr0 = 0;
  double t_bar_s = 0;
  double period_s = 0;           // T
  double t_p_s = 0;              // time of the curve's maximum
  double f_p_kN_per_m = 0;       // the curve's maximum
  double t_p_first_s = 0;        // first-peak time of Eq. 11: t_p* T
  double f_res_kN_per_m = 0;
  double h_res_m = 0;
  double h_res_star = 0;
  double k_res_star = 0;
  double u_r_m_per_s = 0;
  double c_n = 0, b = 0, c1 = 0, c2 = 0;
  double impulse_kNs_per_m = 0;  // trapezoidal integral of f over [0, t_end]
  double t_end_s = 0;
};

// The loading function for one case with one coefficient set (double).
class LoadingFunction {
 public:
  // Throws InputError (naming the inputs) when the function is undefined for
  // this case: invalid inputs, Fr0^2 + a1 <= 0, u_r <= 0, c1 or c2 <= 0,
  // alpha0 = 90 deg with the per-t_bar contact height. Without `shape`, the
  // set's contact_height_shape (exponential for the published set).
  LoadingFunction(const ImpactCase& c, const CoefficientSet& coefficients,
                  std::optional<ContactHeightShape> shape = std::nullopt);

  const ImpactCase& impact_case() const { return case_; }
  const LoadingTerms<double>& terms() const { return terms_; }

  double ForceStarAt(double t_s) const { return ForceStar(t_s / terms_.period_s, terms_); }
  double ForceAt_kN_per_m(double t_s) const;
  double ContactHeightAt_m(double t_s) const;
  double ResidualForce_kN_per_m() const;

  // Default end time: the curve has settled when the decay function has
  // fallen below 1e-3 and the contact height is within 1e-3 of its growth to
  // h_res*:  t_end = T max[(ln 1000/c2)^(1/c1), t_bar* + ln 1000/b]; where
  // h_res* <= 1 the second term is the end of the linear rise, h_res* t_bar*;
  // with the per-t_bar form it is t_bar* (1 + ln 1000/b).
  double SettleTime_s() const;

  // Samples f at t = 0, dt, ..., up to and including t_end (n = floor(t_end/dt
  // + 1/2) + 1 samples). Fills `out` (resized; pass the same Curve to reuse
  // its memory).
  void Sample(double t_end_s, double dt_s, Curve* out) const;

  PredictionSummary Summarize(const Curve& curve) const;

  // Design channels at the curve's times: the contact height h(t) [m] and the
  // overturning moment about the base per unit width [kN m/m], from Eq. 7's
  // two parts as the paper derives them: the inertial part f_i* xi is the
  // integral of a uniform pressure over h (resultant at h/2), the residual
  // part f_res* (1 - xi) of a linear one (resultant at h/3). The height of
  // the resultant is M/f.
  void DesignChannels(const Curve& curve, std::vector<double>* h_m,
                      std::vector<double>* moment_kNm_per_m) const;

 private:
  ImpactCase case_;
  LoadingTerms<double> terms_;
  double force_scale_kN_per_m_;
};

// Number of samples Sample() produces; throws InputError past kMaxSamples.
inline constexpr std::size_t kMaxCurveSamples = 50'000'000;
std::size_t CurveSampleCount(double t_end_s, double dt_s);

// The one message for TermsStatus::kTBarZero: "alpha0 = 90; must be in
// (0, 90) deg for the contact height tbar (...)".
std::string TBarZeroMessage(double alpha0_deg);

}  // namespace impactfit::fit
