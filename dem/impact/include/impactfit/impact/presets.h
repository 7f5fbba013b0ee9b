// Presets: speed against error (docs/campaign.md, "Presets"). A preset fixes the grain size
// rule (D from h0, L and n0), the time-step safety factor, the output
// interval and the stopping rule; the table lives in presets.cc, nowhere else.
//
// Grain size. `paper` keeps D/h0 <= 0.067 (Appendix D): D = min(0.2 m,
// h0/15). `quick` wants D = h0/6, but the contact-free packing refuses n0
// below SceneConfig::MinReachablePorosity(), which grows with D/h0 (about
// 0.37 + 0.3 D (1/h0 + 1/L) at b = 8 D): at D = h0/6 only n0 >= 0.42 is
// reachable. So `quick` takes the largest D <= h0/6 whose bound lies
// `porosity_margin` below n0 (found by bisection on the scene's own rule, so
// this file never restates it); the n0 = 0.40 cases get D ~ h0/12.
//
// Stopping. A run ends when the mass is at rest: the kinetic energy stays
// below at_rest_fraction x its initial value for at_rest_duration_s. Or at a
// time limit, from the time a sliding block takes to stop on the base,
// t_stop = u0/(mu_b g): limit = time_limit_factor t_stop + time_limit_extra_s,
// capped at max_time_s. The whole mass cannot move for longer than a block
// braked by base friction alone (grain-grain friction and the obstacle only
// brake it more), so the limit is reached only by a mass still trickling.
//
// Effective length (opt-in, `--effective-length`). A
// mass longer than effective_length_over_h0 x h0 is simulated over its front
// part only: L_sim = min(L, 30 h0). This is an empirical rule, measured, not a
// proof that the dropped grains cannot reach the pile (docs/economy.md,
// "Scene economy": quick preset, 2-4 seeds per length, differences of the
// seed means with their standard errors):
//  - a bound from sliding and passive thrust, u0^2/(2 mu_b g) + k_p (h0 +
//    u0^2/(2 g))/(2 mu_b), x 1.2, is wrong: at h0 3, u0 2 it cuts L = 60 to
//    25 m and loses 42 +- 23 % of f_res and 35 +- 20 % of the impulse (every
//    seed lower). The residual thrust of a long deposit comes from the whole
//    mass pushing, not from a passive wedge of a few h0;
//  - 20 h0 (the paper's validity bound L/h0 > 20; at h0 2 it cuts the L = 60
//    rows to 40 m, half their cost) gave f_res +1 to +12 %, impulse -6 to
//    +11 % (u0 2, 8, 12 m/s): not distinguishable from zero (< 1.4 SE) but
//    one impulse difference exceeds the seed sd, and the L-dependence at
//    low u0 reaches at least 8 h0, so it is not adopted;
//  - at h0 3, u0 8, L = 120 m cut to 90, 80, 60 or 45 m stays within the
//    seed scatter (120 -> 90: f_res +10 +- 11 %, impulse +2 +- 5 %).
// 30 h0 is therefore kept: on paper80 it touches only C68 (L 120 m, h0 3 m
// -> 90 m), about 0.5 % of the campaign's particle-steps. With quick's seed
// scatter (f_res sd 7-29 %) no length here can be shown to be within 2 %.
// Off by default. f_max cannot depend on such a cut at all (it occurs before
// t = 0.33 s, before any wave has gone to the rear of a 40 m mass and back).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace impactfit::impact {

struct Preset {
  std::string name;
  std::string description;
  double D_over_h0 = 1.0 / 15.0;  // target D/h0
  double D_cap_m = 0.2;           // D never above this (paper: Table 1's 0.2 m)
  bool shrink_D_for_n0 = false;   // quick: reduce D until n0 is reachable
  double porosity_margin = 0.002; // n0 - n_min(D) kept when shrinking
  double time_step_safety = 0.2;
  // Verlet skin as a fraction of D (the engine's default 0.02 m is 0.1 D at
  // D = 0.2 m; at D = 0.5 m it would rebuild the lists ~2.5x as often).
  double skin_over_D = 0.1;
  // Guard rail on overlaps (fraction of the smaller radius). At u0 = 12 m/s
  // the grains pressed on the obstacle reach 0.25 (the engine's default) with
  // 13.8 steps per contact: the soft contact (kn/D = 300 MPa) under the
  // impact pressure, not a time step too large, and independent of D (force
  // per contact ~ sigma d^2, stiffness x radius ~ d^2). 0.4 still stops a
  // real blow-up, whose overlaps grow without bound within a few steps.
  double max_overlap_fraction = 0.4;
  double output_interval_s = 1e-3;
  double at_rest_fraction = 1e-3;
  double at_rest_duration_s = 0.2;
  double time_limit_factor = 1.5;
  double time_limit_extra_s = 1.0;
  double max_time_s = 20.0;
  // Effective length: with --effective-length the mass is simulated over
  // min(L, effective_length_over_h0 x h0) (see the essay above).
  double effective_length_over_h0 = 30.0;
};

// The table: "quick", then "paper".
const std::vector<Preset>& Presets();
// nullptr if unknown.
const Preset* FindPreset(std::string_view name);
// "quick, paper" (for messages).
std::string PresetNames();

// Mean grain diameter the preset gives a case [m]. For shrink_D_for_n0, if
// even D = h0/60 cannot reach n0 the h0/60 value is returned and the scene's
// validation reports the infeasible n0.
double PresetDiameter_m(const Preset& preset, double h0_m, double L_m, double n0,
                        double width_factor = 8.0);

// Length of mass simulated [m] under the effective-length rule: min(L, factor x h0).
double PresetEffectiveLength_m(const Preset& preset, double h0_m, double L_m);
// The rule as recorded in a dataset's config, e.g. "min(L, 30 h0)".
std::string PresetEffectiveLengthRule(const Preset& preset);

// Time limit of a run [s] (see the essay above).
double PresetTimeLimit_s(const Preset& preset, double u0_m_per_s, double base_friction,
                         double gravity_m_per_s2 = 9.81);

}  // namespace impactfit::impact
