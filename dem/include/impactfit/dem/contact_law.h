// The linear contact law of the PFC3D model (docs/model.md §2), as stateless
// kernels shared by grain-grain and grain-wall contacts.
//
// Normal: a linear spring on the overlap delta = r_a + r_b - |x_a - x_b| > 0,
//   F_n = k_n·delta - c_n·(v_rel·n),
// with n the unit normal from b to a and v_rel = v_a - v_b. The dashpot c_n
// is zero by default (the paper uses no damping). As in PFC3D's default
// viscous mode and LAMMPS gran/hooke, the dashpot acts in full while the
// grains overlap (F_n may become slightly attractive just before the contact
// opens); this is what makes the restitution coefficient of a binary
// collision exactly e = exp(-pi·zeta/sqrt(1 - zeta^2)), zeta = c/(2·sqrt(m_eff·k)),
// the relation used to set c from a restitution coefficient.
//
// Tangential: a linear spring on the accumulated tangential displacement xi
// (the contact history, a 3-vector), F_t = -k_t·xi - c_t·v_t, with the Coulomb
// limit |F_t| <= mu·max(F_n, 0). Each step (i) xi is rotated into the current
// tangent plane (its normal component is removed and its length restored, as
// in LAMMPS gran/hooke/history), (ii) xi += v_t·dt, the relative tangential
// velocity times the step, and (iii) if the trial force exceeds the limit, the
// force is scaled back onto the Coulomb circle and xi is set to the spring
// length that reproduces it: the difference is slip. The energy dissipated
// by friction is the work done on the tangential spring during the step (the
// trapezoid of its force along the step's displacement, exactly as velocity
// Verlet transfers it to the grains) minus the change of its stored energy:
// mu·F_n·|ds| while sliding steadily, the released spring energy when the
// limit drops on unloading. The audit then closes to the integrator's own
// O(dt^2) error. When the contact opens xi is reset to zero;
// the tangential elastic energy still stored in it, k_t·|xi|^2/2, is counted
// as friction-dissipated so that the energy audit closes.
//
// Stiffness per contact (docs/model.md §2.2; the paper leaves the rule open):
//   series:   k = (k/D)·D_1·D_2/(D_1 + D_2)
//   mean:     k = (k/D)·(D_1 + D_2)/2
//   constant: k = (k/D)·D_mean for every contact (LAMMPS gran/hooke/history)
// where k/D is kn/D (normal) or ks/D (shear). A wall counts as a ball of the
// grain's own size, so series gives (k/D)·D/2 and mean gives (k/D)·D for a
// grain of diameter D on a wall. All three rules are one expression
//   k = a·r_1·r_2/(r_1 + r_2) + b·(r_1 + r_2) + c
// with (a, b, c) = (2·k/D, 0, 0), (0, k/D, 0) or (0, 0, k/D·D_mean), which the
// inner loop evaluates without branching.
//
// Swapping a and b negates n, v_rel and xi exactly in IEEE arithmetic (the
// rounding is symmetric in sign), so the force on b is bit for bit the
// negative of the force on a.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

#include "impactfit/dem/vec3.h"

namespace impactfit::dem {

enum class StiffnessRule { kSeries, kMean, kConstant };

// Coefficients (a, b, c) of k = a·r1·r2/(r1 + r2) + b·(r1 + r2) + c, see above.
struct StiffnessCoefficients {
  double a_N_per_m2 = 0.0;
  double b_N_per_m2 = 0.0;
  double c_N_per_m = 0.0;

  double Evaluate(double r1_m, double r2_m) const {
    const double rs = r1_m + r2_m;
    return a_N_per_m2 * (r1_m * r2_m / rs) + b_N_per_m2 * rs + c_N_per_m;
  }
  // A grain of radius r on a wall (a ball of its own size): r·r/(2r) = r/2,
  // written without the division of Evaluate(r, r).
  double EvaluateWall(double r_m) const {
    return a_N_per_m2 * (0.5 * r_m) + b_N_per_m2 * (r_m + r_m) + c_N_per_m;
  }
};

inline StiffnessCoefficients MakeStiffness(StiffnessRule rule, double stiffness_per_diameter_Pa,
                                           double mean_diameter_m) {
  switch (rule) {
    case StiffnessRule::kSeries:
      return {2.0 * stiffness_per_diameter_Pa, 0.0, 0.0};
    case StiffnessRule::kMean:
      return {0.0, stiffness_per_diameter_Pa, 0.0};
    case StiffnessRule::kConstant:
      return {0.0, 0.0, stiffness_per_diameter_Pa * mean_diameter_m};
  }
  return {};
}

// Contact stiffness between grains of diameters d1, d2 [N/m].
inline double GrainGrainStiffness(StiffnessRule rule, double stiffness_per_diameter_Pa,
                                  double d1_m, double d2_m, double mean_diameter_m) {
  return MakeStiffness(rule, stiffness_per_diameter_Pa, mean_diameter_m)
      .Evaluate(0.5 * d1_m, 0.5 * d2_m);
}
// Contact stiffness between a grain of diameter d and a wall [N/m].
inline double GrainWallStiffness(StiffnessRule rule, double stiffness_per_diameter_Pa, double d_m,
                                 double mean_diameter_m) {
  return MakeStiffness(rule, stiffness_per_diameter_Pa, mean_diameter_m).EvaluateWall(0.5 * d_m);
}

// Damping ratio zeta that gives restitution e for a linear spring-dashpot:
// e = exp(-pi·zeta/sqrt(1 - zeta^2))  =>  zeta = -ln e / sqrt(pi^2 + ln^2 e).
inline double DampingRatioFromRestitution(double restitution) {
  const double l = std::log(restitution);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

struct ContactCoefficients {
  double kn_N_per_m = 0.0;
  double kt_N_per_m = 0.0;
  double friction = 0.0;      // mu, dimensionless
  double cn_N_s_per_m = 0.0;  // normal dashpot
  double ct_N_s_per_m = 0.0;  // tangential dashpot
};

// Energies of one contact during one step [J]; the kernel adds to them.
struct ContactEnergy {
  double elastic_J = 0.0;   // stored now: kn·delta^2/2 + kt·|xi|^2/2
  double friction_J = 0.0;  // dissipated by slip this step
  double damping_J = 0.0;   // dissipated by the dashpots this step
};

// Force on body a from body b for a contact with unit normal n (from b to a),
// overlap delta > 0 and relative velocity v_rel = v_a - v_b over the step dt.
// `spring` is the contact history xi of a relative to b, updated in place.
//
// Written without branches (every operation executed, results selected) so
// that the force pass can evaluate it on several contacts per SIMD
// instruction; the selects make no difference to the values.
inline Vec3 LinearContactForce(const Vec3& n, double overlap_m, const Vec3& v_rel,
                               const ContactCoefficients& c, double dt_s, Vec3& spring,
                               ContactEnergy& energy) {
  const double vn = Dot(v_rel, n);
  const double fn = c.kn_N_per_m * overlap_m - c.cn_N_s_per_m * vn;
  const Vec3 vt = v_rel - vn * n;

  // Rotate the history into the current tangent plane, keeping its length:
  // scale by sqrt(|xi_old|^2/|xi_rotated|^2) = sqrt(1 + x).
  const double xi_n = Dot(spring, n);
  const Vec3 xi_rot = spring - xi_n * n;
  const double old2 = Norm2(spring);
  const double new2 = Norm2(xi_rot);
  const double x = (old2 - new2) / (new2 > 0.0 ? new2 : 1.0);
  const Vec3 xi_start = std::sqrt(1.0 + x) * xi_rot;
  const Vec3 ds = dt_s * vt;
  const Vec3 xi_trial = xi_start + ds;

  const Vec3 ft_trial = -(c.kt_N_per_m * xi_trial + c.ct_N_s_per_m * vt);
  const double limit = c.friction * std::max(fn, 0.0);
  const double ft2 = Norm2(ft_trial);
  const bool slip = ft2 > limit * limit;
  const double on_limit = limit / std::sqrt(ft2 > 0.0 ? ft2 : 1.0);
  const double scale = slip ? on_limit : 1.0;
  const Vec3 ft = scale * ft_trial;
  const Vec3 xi_slipped = (-1.0 / c.kt_N_per_m) * (ft + c.ct_N_s_per_m * vt);
  const Vec3 xi{slip ? xi_slipped.x : xi_trial.x, slip ? xi_slipped.y : xi_trial.y,
                slip ? xi_slipped.z : xi_trial.z};
  // Dissipated = work done on the spring over the step (trapezoid of the
  // spring force along ds, as velocity Verlet integrates it) minus the
  // change of its stored energy. Zero while sticking; mu·F_n·|ds| while
  // sliding steadily; the released spring energy when the limit drops.
  const double dissipated =
      0.5 * c.kt_N_per_m * (Dot(xi_start + xi, ds) - (Norm2(xi) - Norm2(xi_start)));
  energy.friction_J += slip ? dissipated : 0.0;
  spring = xi;
  energy.elastic_J +=
      0.5 * (c.kn_N_per_m * overlap_m * overlap_m + c.kt_N_per_m * Norm2(xi));
  energy.damping_J += dt_s * (c.cn_N_s_per_m * vn * vn + c.ct_N_s_per_m * Norm2(vt));
  return fn * n + ft;
}

}  // namespace impactfit::dem
