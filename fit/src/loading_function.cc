#include "impactfit/fit/loading_function.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "decay_batch.h"
#include "impactfit/core/error.h"
#include "impactfit/core/format.h"

namespace impactfit::fit {
namespace {

constexpr double kSettleFraction = 1e-3;  // xi and the h* growth below this: settled

}  // namespace

std::string TBarZeroMessage(double alpha0_deg) {
  return "alpha0 = " + FormatNumber(alpha0_deg, 10) +
         "; must be in (0, 90) deg for the contact height tbar (--contact-height tbar or the "
         "coefficient file's contact_height_shape: b is a rate per unit t_bar, and t_bar = 0 at "
         "alpha0 = 90, Eq. 2)";
}

Violations ImpactCase::Validate() const {
  Violations v;
  auto positive = [&v](const char* name, double x, const char* what) {
    if (!std::isfinite(x) || !(x > 0.0))
      v.Add(std::string(name) + " = " + FormatNumber(x, 10) + "; must be a finite number > 0 (" + what +
                  ")");
  };
  positive("h0", h0_m, "flow height, m");
  if (!std::isfinite(alpha0_deg) || !(alpha0_deg > 0.0) || !(alpha0_deg <= 90.0))
    v.Add("alpha0 = " + FormatNumber(alpha0_deg, 10) +
                "; must be in (0, 90] (front inclination from the horizontal, degrees)");
  positive("u0", u0_m_per_s, "impact velocity, m/s");
  if (!std::isfinite(n0) || !(n0 > 0.0) || !(n0 < 1.0))
    v.Add("n0 = " + FormatNumber(n0, 10) + "; must be in (0, 1) (porosity)");
  if (L_m) positive("L", *L_m, "mass length, m");
  if (D_m) positive("D", *D_m, "mean grain diameter, m");
  positive("rho_s", rho_s_kg_per_m3, "grain density, kg/m^3");
  positive("g", g_m_per_s2, "gravity, m/s^2");
  return v;
}

LoadingFunction::LoadingFunction(const ImpactCase& c, const CoefficientSet& coefficients,
                                 std::optional<ContactHeightShape> shape)
    : case_(c), force_scale_kN_per_m_(c.ForceScale_N_per_m() / 1000.0) {
  Violations violations;
  violations.Append(c.Validate());
  const MaterialConstants& m = coefficients.material;
  for (auto& message : ValidateMaterialConstants(m)) violations.Add(std::move(message));
  for (const auto& info : CoefficientTable()) {
    if (!std::isfinite(coefficients[info.id]))
      violations.Add(std::string(info.name) + " = " + FormatNumber(coefficients[info.id], 10) +
                     ": coefficient must be a finite number");
  }
  violations.ThrowIfAny();

  const std::string inputs = "h0 = " + FormatNumber(c.h0_m, 10) + " m, alpha0 = " + FormatNumber(c.alpha0_deg, 10) +
                             " deg, u0 = " + FormatNumber(c.u0_m_per_s, 10) + " m/s, n0 = " + FormatNumber(c.n0, 10);
  switch (ComputeTerms(c, coefficients.data(), m, shape.value_or(coefficients.contact_height_shape),
                       &terms_)) {
    case TermsStatus::kOk:
      break;
    case TermsStatus::kTBarZero:
      throw InputError(TBarZeroMessage(c.alpha0_deg));
    case TermsStatus::kHresUndefined:
      throw InputError("the residual height is undefined for " + inputs + ": Fr0^2 + a1 = " +
                       FormatNumber(terms_.h_res_star_sq, 10) +
                       " <= 0 (Eqs. 13-14; Fr0 = " + FormatNumber(terms_.fr0, 10) +
                       "); raise alpha0 or u0 (the formula holds for alpha0 >= 40 deg)");
    case TermsStatus::kNonPositivePeriod:
      throw InputError("the rarefaction-wave velocity u_r = " + FormatNumber(terms_.u_r_m_per_s, 10) +
                       " m/s is not positive for " + inputs + " (Eq. 20)");
    case TermsStatus::kNoDecay:
      throw InputError("the decay function does not decay for " + inputs + ": c1 = " +
                       FormatNumber(terms_.c1, 10) + ", c2 = " + FormatNumber(terms_.c2, 10) +
                       "; both must be > 0 (Eqs. 21-24)");
  }
}

double LoadingFunction::ForceAt_kN_per_m(double t_s) const {
  return ForceStarAt(t_s) * force_scale_kN_per_m_;
}

double LoadingFunction::ContactHeightAt_m(double t_s) const {
  return ContactHeightStar(t_s / terms_.period_s, terms_) * case_.h0_m;
}

double LoadingFunction::ResidualForce_kN_per_m() const {
  return terms_.f_res_star * force_scale_kN_per_m_;
}

double LoadingFunction::SettleTime_s() const {
  const double log_inv = std::log(1.0 / kSettleFraction);
  double t_star = std::pow(log_inv / terms_.c2, 1.0 / terms_.c1);
  if (terms_.h_res_star > 1.0 && terms_.b > 0.0)
    t_star = std::max(t_star, terms_.shape == ContactHeightShape::kPerTBar
                                  ? terms_.t_bar_star * (1.0 + log_inv / terms_.b)
                                  : terms_.t_bar_star + log_inv / terms_.b);
  else  // h* rises linearly to min(1, h_res*) and stays there
    t_star = std::max(t_star, std::min(1.0, terms_.h_res_star) * terms_.t_bar_star);
  return t_star * terms_.period_s;
}

std::size_t CurveSampleCount(double t_end_s, double dt_s) {
  if (!std::isfinite(dt_s) || !(dt_s > 0.0))
    throw InputError("dt = " + FormatNumber(dt_s, 10) + "; must be a finite number > 0 (s)");
  if (!std::isfinite(t_end_s) || !(t_end_s >= 0.0))
    throw InputError("t_end = " + FormatNumber(t_end_s, 10) + "; must be a finite number >= 0 (s)");
  const double n = std::floor(t_end_s / dt_s + 0.5) + 1.0;
  if (n > static_cast<double>(kMaxCurveSamples))
    throw InputError("t_end/dt = " + FormatNumber(t_end_s, 10) + " s / " + FormatNumber(dt_s, 10) + " s gives " + FormatNumber(n, 10) +
                     " samples; must be at most " + FormatNumber(static_cast<double>(kMaxCurveSamples), 10) +
                     " (give a shorter --t-end or a larger --dt)");
  return static_cast<std::size_t>(n);
}

// The sampled path is the hot one (a 5 s curve at 1 ms in < 50 us). On the
// uniform grid t_i = i dt two of the four transcendental terms follow exact
// recurrences: the phase of cos[pi (t* - t_p*)] advances by a fixed angle
// (a complex rotation) and exp(-b (t* - t_bar*)) by a fixed ratio. Both are
// re-anchored with direct evaluations every kAnchor samples, which bounds the
// accumulated rounding to ~kAnchor ulp (tests compare with ForceStar to 1e-12).
// xi = exp(-c2 t*^c1) is evaluated first for the whole grid in a vectorised
// pass (decay_batch.h), into the output buffer that then receives f.
void LoadingFunction::Sample(double t_end_s, double dt_s, Curve* out) const {
  constexpr std::size_t kAnchor = 64;
  const std::size_t n = CurveSampleCount(t_end_s, dt_s);
  out->dt_s = dt_s;
  out->t_s.resize(n);
  out->force_kN_per_m.resize(n);
  const LoadingTerms<double>& p = terms_;
  const double dts = dt_s / p.period_s;  // step in t*
  const double omega = std::numbers::pi * dts;
  const double rot_c = std::cos(omega), rot_s = std::sin(omega);
  // Both exponential forms: h* = h_res* - (h_res* - 1) exp(-rate (t* - t_bar*)),
  // with rate = b (per unit T) or b/t_bar* (per unit t_bar, t_bar* > 0 there).
  const bool per_tbar = p.shape == ContactHeightShape::kPerTBar;
  const bool grows =
      p.h_res_star >= 1.0 && (p.shape == ContactHeightShape::kExponential || per_tbar);
  const double rate = per_tbar ? p.b / p.t_bar_star : p.b;
  const double growth_ratio = std::exp(-rate * dts);
  double* t_out = out->t_s.data();
  double* f_out = out->force_kN_per_m.data();
  for (std::size_t i = 0; i < n; ++i) f_out[i] = static_cast<double>(i) * dts;
  internal::DecayXiBatch(f_out, n, p.c1, p.c2, f_out);
  double cph = 0, sph = 0, growth = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double ts = static_cast<double>(i) * dts;
    if (i % kAnchor == 0) {
      const double phase = std::numbers::pi * (ts - p.t_p_star);
      cph = std::cos(phase);
      sph = std::sin(phase);
      growth = std::exp(-rate * (ts - p.t_bar_star));
    }
    double h_star;
    if (grows && ts >= p.t_bar_star) {
      h_star = p.h_res_star - (p.h_res_star - 1.0) * growth;
    } else {
      h_star = ContactHeightStar(ts, p);
    }
    const double xi = f_out[i];
    const double f_i = p.inertial_prefactor * h_star * (cph * cph);
    t_out[i] = static_cast<double>(i) * dt_s;
    f_out[i] = (f_i * xi + p.f_res_star * (1.0 - xi)) * force_scale_kN_per_m_;
    // Advance the recurrences to sample i + 1.
    const double c_next = cph * rot_c - sph * rot_s;
    sph = sph * rot_c + cph * rot_s;
    cph = c_next;
    growth *= growth_ratio;
  }
}

void LoadingFunction::DesignChannels(const Curve& curve, std::vector<double>* h_m,
                                     std::vector<double>* moment_kNm_per_m) const {
  const LoadingTerms<double>& p = terms_;
  const std::size_t n = curve.t_s.size();
  h_m->resize(n);
  moment_kNm_per_m->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double ts = curve.t_s[i] / p.period_s;
    const double h_star = ContactHeightStar(ts, p);
    const double c = std::cos(std::numbers::pi * (ts - p.t_p_star));
    const double xi = DecayXi(ts, p);
    const double inertial = p.inertial_prefactor * h_star * c * c * xi * force_scale_kN_per_m_;
    const double residual = p.f_res_star * (1.0 - xi) * force_scale_kN_per_m_;
    const double h = h_star * case_.h0_m;
    (*h_m)[i] = h;
    (*moment_kNm_per_m)[i] = inertial * h / 2.0 + residual * h / 3.0;
  }
}

PredictionSummary LoadingFunction::Summarize(const Curve& curve) const {
  PredictionSummary s;
  s.fr0 = terms_.fr0;
  s.t_bar_s = case_.TBar_s();
  s.period_s = terms_.period_s;
  s.t_p_first_s = terms_.t_p_star * terms_.period_s;
  s.f_res_kN_per_m = ResidualForce_kN_per_m();
  s.h_res_star = terms_.h_res_star;
  s.h_res_m = terms_.h_res_star * case_.h0_m;
  s.k_res_star = terms_.k_res_star;
  s.u_r_m_per_s = terms_.u_r_m_per_s;
  s.c_n = terms_.c_n;
  s.b = terms_.b;
  s.c1 = terms_.c1;
  s.c2 = terms_.c2;
  const auto& f = curve.force_kN_per_m;
  if (!f.empty()) {
    const auto it = std::max_element(f.begin(), f.end());
    s.f_p_kN_per_m = *it;
    s.t_p_s = curve.t_s[static_cast<std::size_t>(it - f.begin())];
    s.t_end_s = curve.t_s.back();
    double impulse = 0;
    for (std::size_t i = 1; i < f.size(); ++i) impulse += 0.5 * (f[i] + f[i - 1]);
    s.impulse_kNs_per_m = impulse * curve.dt_s;
  }
  return s;
}

}  // namespace impactfit::fit
