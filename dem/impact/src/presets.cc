#include "impactfit/impact/presets.h"

#include <algorithm>
#include <cmath>

#include "impactfit/core/format.h"
#include "impactfit/scene/scene_config.h"

namespace impactfit::impact {

// One row per preset, every field given (presets.h says what each means).
const std::vector<Preset>& Presets() {
  static const std::vector<Preset> table = {
      {.name = "quick",
       .description = "coarse: D = h0/6 (smaller where n0 needs it), dt safety 0.3, 5 ms output",
       .D_over_h0 = 1.0 / 6.0,
       .D_cap_m = 1e9,
       .shrink_D_for_n0 = true,
       .porosity_margin = 0.002,
       .time_step_safety = 0.3,
       .skin_over_D = 0.1,
       .max_overlap_fraction = 0.4,
       .output_interval_s = 5e-3,
       .at_rest_fraction = 2e-3,
       .at_rest_duration_s = 0.1,
       .time_limit_factor = 1.5,
       .time_limit_extra_s = 0.5,
       .max_time_s = 10.0,
       .effective_length_over_h0 = 30.0},
      {.name = "paper",
       .description = "paper-grade: D = min(0.2 m, h0/15) (D/h0 <= 0.067), dt safety 0.2, 1 ms output",
       .D_over_h0 = 1.0 / 15.0,
       .D_cap_m = 0.2,
       .shrink_D_for_n0 = false,
       .porosity_margin = 0.002,
       .time_step_safety = 0.2,
       .skin_over_D = 0.1,
       .max_overlap_fraction = 0.4,
       .output_interval_s = 1e-3,
       .at_rest_fraction = 1e-3,
       .at_rest_duration_s = 0.2,
       .time_limit_factor = 1.5,
       .time_limit_extra_s = 1.0,
       .max_time_s = 20.0,
       .effective_length_over_h0 = 30.0},
  };
  return table;
}

const Preset* FindPreset(std::string_view name) {
  for (const Preset& p : Presets())
    if (p.name == name) return &p;
  return nullptr;
}

std::string PresetNames() {
  std::string s;
  for (const Preset& p : Presets()) s += (s.empty() ? "" : ", ") + p.name;
  return s;
}

double PresetDiameter_m(const Preset& preset, double h0_m, double L_m, double n0,
                        double width_factor) {
  const double d = std::min(preset.D_cap_m, h0_m * preset.D_over_h0);
  if (!preset.shrink_D_for_n0) return d;
  scene::SceneConfig c;
  c.h0_m = h0_m;
  c.L_m = L_m;
  c.n0 = n0;
  c.width_factor = width_factor;
  auto reachable = [&](double D) {
    c.D_m = D;
    return c.MinReachablePorosity() <= n0 - preset.porosity_margin;
  };
  if (!(h0_m > 0) || !(L_m > 0) || !std::isfinite(n0) || reachable(d)) return d;
  double lo = h0_m / 60.0, hi = d;
  if (!reachable(lo)) return lo;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (reachable(mid) ? lo : hi) = mid;
  }
  return lo;
}

double PresetEffectiveLength_m(const Preset& preset, double h0_m, double L_m) {
  const double cap = preset.effective_length_over_h0 * h0_m;
  return cap > 0 && cap < L_m ? cap : L_m;
}

std::string PresetEffectiveLengthRule(const Preset& preset) {
  return "min(L, " + FormatNumber(preset.effective_length_over_h0) + " h0)";
}

double PresetTimeLimit_s(const Preset& preset, double u0_m_per_s, double base_friction,
                         double gravity_m_per_s2) {
  const double t_stop = base_friction > 0 ? u0_m_per_s / (base_friction * gravity_m_per_s2)
                                          : preset.max_time_s;
  return std::min(preset.max_time_s,
                  preset.time_limit_factor * t_stop + preset.time_limit_extra_s);
}

}  // namespace impactfit::impact
