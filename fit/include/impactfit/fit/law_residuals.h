// Residual functors of the law fits and of the per-case Eq. 7 fit, templated
// on the scalar so that Ceres differentiates them automatically
// (ceres::AutoDiffCostFunction<Functor, 1, P>). This header includes no Ceres
// header: only the translation units that build problems do.
//
// Every law functor evaluates one case: the residual is
//   r = sqrt(w) (y - m(x; p)) / s,
// with y the case's measured feature, s its standard error (or 1 when the
// fit uses unit weights and estimates the noise), w the case weight, and
// m the law from laws.h -- the formulas are not repeated here. The models
// are tiny structs with
//   template <typename T> bool operator()(const LawObservation&, const T* p, T* m) const;
// returning false where the law is undefined (Ceres then rejects the step).
//
// Parameterisations (p, in order):
//   A1Model     (a1_slope, a1_intercept)       m = h_res* = sqrt(Fr0^2 + a1)      Eqs. 13-14
//   KresModel   (kres_break, kres_exponent)     m = k_res*(Fr0), k_p held          Eq. 15
//   CnModel     (cn_slope, cn_intercept)        m = c_n = t_p/t_bar                Eq. 16
//   GrowthModel (b_decay, q2, q1, q0)           m = b with a2 a quadratic in the
//               CENTRED AND SCALED x = (alpha0 - centre)/scale; the law fit maps
//               (q2, q1, q0) back to (a2_quad, a2_lin, a2_const)             Eqs. 18-19
//   UrModel     (ur_coeff, ur_exponent)         m = u_r, u_m per case              Eq. 20
//   C1Model     (c1_amp, a3_slope, a3_intercept) m = c1                            Eqs. 21-22
//   C2Model     (c2_slope, a4_slope, a4_intercept) m = c2                          Eqs. 23-24
#pragma once

#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include "impactfit/fit/laws.h"
#include "impactfit/fit/loading_function.h"

namespace impactfit::fit {

// What one case contributes to one law fit.
struct LawObservation {
  double fr0 = 0;          // Eq. 4
  double alpha0_deg = 0;   // front inclination
  double psi0 = 0;         // n0 - n_cr
  double u_m_m_per_s = 0;  // compression-wave velocity for this case (u_r law)
  double y = 0;            // measured feature
  double factor = 1;       // sqrt(w)/s, the whitening and weighting factor
  double t_bar_star = 0;   // t_bar/T of the case (c_n law: the period of its residual)
};

struct A1Model {
  static constexpr int kNumParameters = 2;
  template <typename T>
  bool operator()(const LawObservation& o, const T* p, T* m) const {
    using std::sqrt;
    const T h_sq = HresStarSquared(o.fr0, o.alpha0_deg, p[0], p[1]);
    if (!(h_sq > 0.0)) return false;
    *m = sqrt(h_sq);
    return true;
  }
};

struct KresModel {
  static constexpr int kNumParameters = 2;
  double k_p = 0;
  template <typename T>
  bool operator()(const LawObservation& o, const T* p, T* m) const {
    if (!(p[0] > 0.0)) return false;
    *m = KresStar(o.fr0, k_p, p[0], p[1]);
    return true;
  }
};

// c_n is observed through the phase t_p* = c_n t_bar* of Eq. 9's cos^2,
// which has period 1 in t_p*: the sample y = t_p*/t_bar* (t_p* in [0, 1)) is
// defined modulo 1/t_bar*. The residual has the same period,
//   r = factor sin(pi t_bar* (y - c_n)) / (pi t_bar*),
// equal to factor (y - c_n) to second order, so a case whose phase is a
// whole period away from the law's counts as agreeing (as it does in f(t)).
struct CnModel {
  static constexpr int kNumParameters = 2;
  static constexpr bool kPeriodicInTbarStar = true;
  template <typename T>
  bool operator()(const LawObservation& o, const T* p, T* m) const {
    *m = Cn(o.psi0, p[0], p[1]);
    return true;
  }
};

struct GrowthModel {
  static constexpr int kNumParameters = 4;
  double centre_deg = 0;  // alpha0 centre of the quadratic
  double scale_deg = 1;   // alpha0 scale of the quadratic
  template <typename T>
  bool operator()(const LawObservation& o, const T* p, T* m) const {
    const double x = (o.alpha0_deg - centre_deg) / scale_deg;
    *m = GrowthRateB(o.fr0, x, p[0], p[1], p[2], p[3]);
    return true;
  }
};

struct UrModel {
  static constexpr int kNumParameters = 2;
  template <typename T>
  bool operator()(const LawObservation& o, const T* p, T* m) const {
    *m = RarefactionVelocity(o.fr0, o.u_m_m_per_s, p[0], p[1]);
    return true;
  }
};

struct C1Model {
  static constexpr int kNumParameters = 3;
  template <typename T>
  bool operator()(const LawObservation& o, const T* p, T* m) const {
    *m = DecayShapeC1(o.fr0, o.alpha0_deg, p[0], p[1], p[2]);
    return true;
  }
};

struct C2Model {
  static constexpr int kNumParameters = 3;
  template <typename T>
  bool operator()(const LawObservation& o, const T* p, T* m) const {
    *m = DecaySpeedC2(o.fr0, o.alpha0_deg, p[0], p[1], p[2]);
    return true;
  }
};

// r = factor (y - m(x; p)) for one case.
template <typename Model>
struct LawResidual {
  LawObservation obs;
  Model model;
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    using std::sin;
    T m;
    if (!model(obs, p, &m)) return false;
    if constexpr (requires { Model::kPeriodicInTbarStar; }) {
      if (obs.t_bar_star > 0.0) {
        const double k = std::numbers::pi * obs.t_bar_star;
        residual[0] = obs.factor * sin(k * (obs.y - m)) / k;
        return true;
      }
    }
    residual[0] = obs.factor * (obs.y - m);
    return true;
  }
};

// The loading terms of a curve with c1 = p[0], c2 = p[1] as the scalar T and
// every other term held at its measured (double) value.
template <typename T>
LoadingTerms<T> DecayTerms(const LoadingTerms<double>& m, const T* p) {
  LoadingTerms<T> q;
  q.fr0 = m.fr0;
  q.fr_um = m.fr_um;
  q.psi0 = m.psi0;
  q.u_r_m_per_s = T(m.u_r_m_per_s);
  q.period_s = T(m.period_s);
  q.t_bar_star = T(m.t_bar_star);
  q.c_n = T(m.c_n);
  q.t_p_star = T(m.t_p_star);
  q.h_res_star_sq = T(m.h_res_star_sq);
  q.h_res_star = T(m.h_res_star);
  q.k_res_star = T(m.k_res_star);
  q.f_res_star = T(m.f_res_star);
  q.b = T(m.b);
  q.c1 = p[0];
  q.c2 = p[1];
  q.inertial_prefactor = m.inertial_prefactor;
  q.shape = m.shape;
  return q;
}

// One sample of the per-case Eq. 7 fit: r = factor (f*_measured - f*(t*; c1, c2)),
// every other term of the loading function held at the case's measured
// values (`terms`, built once per curve). p = (c1, c2). The t* = 0 sample
// with c1 < 1 is safe: DecayXi returns 1 at t* <= 0 without calling pow.
struct DecayCurveResidual {
  double t_star = 0;
  double f_star = 0;
  double factor = 1;
  const LoadingTerms<double>* terms = nullptr;  // owned by the caller, outlives the functor

  template <typename T>
  bool operator()(const T* p, T* residual) const {
    if (!(p[0] > 0.0) || !(p[1] > 0.0)) return false;
    const LoadingTerms<T> q = DecayTerms(*terms, p);
    residual[0] = factor * (f_star - ForceStar(t_star, q));
    return true;
  }
};

// The whole curve in one cost function (ceres::DYNAMIC residuals, one per
// sample): the same residuals as DecayCurveResidual, with the terms built
// once per evaluation instead of once per sample.
struct DecayCurveCost {
  const std::vector<double>* t_star = nullptr;  // owned by the caller
  const std::vector<double>* f_star = nullptr;
  double factor = 1;
  const LoadingTerms<double>* terms = nullptr;

  template <typename T>
  bool operator()(const T* p, T* residual) const {
    if (!(p[0] > 0.0) || !(p[1] > 0.0)) return false;
    const LoadingTerms<T> q = DecayTerms(*terms, p);
    for (std::size_t i = 0; i < t_star->size(); ++i)
      residual[i] = factor * ((*f_star)[i] - ForceStar((*t_star)[i], q));
    return true;
  }
};

}  // namespace impactfit::fit
