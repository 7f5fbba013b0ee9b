#include "impactfit/pipeline/confined_run.h"

#include <cstdio>
#include <optional>

#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/dem/config.h"
#include "impactfit/impact/presets.h"
#include "impactfit/scene/scene_config.h"
#include "impactfit/pipeline/run_options.h"

namespace impactfit::pipeline {
namespace {

// Resolution presets of the confined test. The prism must be long enough
// for the front to travel a measurable time before the reflection from the
// back returns (L/u_m ~ 0.1-0.2 s); h0 = 3 m as in T01.
// quick, like the impact's quick preset, shrinks D where the contact-free
// packing cannot reach n0 at D = 0.3 m (n0 = 0.40 needs D <= 0.28 m).
struct WavePreset {
  const char* name;
  double D_m, h0_m, L_m;
  bool shrink_D_for_n0;
};
constexpr WavePreset kPresets[] = {
    {"quick", 0.3, 3.0, 20.0, true},   // D/h0 = 0.1, ~4,800 grains at n0 = 0.45
    {"paper", 0.2, 3.0, 30.0, false},  // D/h0 = 0.067, ~16,000 grains at n0 = 0.45
};

}  // namespace

std::string ConfinedPresetNames() { return "quick or paper"; }

bool IsConfinedPreset(const std::string& name) {
  for (const auto& p : kPresets)
    if (name == p.name) return true;
  return false;
}

impact::ConfinedTestConfig ResolveConfinedTest(const ConfinedTestOptions& c) {
  Violations v;
  impact::ConfinedTestConfig t;
  const WavePreset* preset = nullptr;
  for (const auto& p : kPresets)
    if (c.preset == p.name) preset = &p;
  if (preset == nullptr) {
    v.Add("--preset = '" + c.preset + "'; must be " + ConfinedPresetNames());
    preset = &kPresets[0];
  }
  t.scene.D_m = preset->D_m;
  t.scene.h0_m = preset->h0_m;
  t.scene.L_m = preset->L_m;
  auto number = [&v](const std::string& option, const std::string& text) {
    return ParseOptionalNumber(option, text, &v);
  };
  const auto n0 = number("--n0", c.n0);
  if (n0) {
    if (!(*n0 > 0.0 && *n0 < 1.0)) v.Add("--n0 = " + c.n0 + "; must be in (0, 1)");
    t.scene.n0 = *n0;
  }
  auto positive = [&](const std::string& option, const std::string& text, double* out) {
    const auto x = number(option, text);
    if (!x) return;
    if (!(*x > 0.0)) v.Add(option + " = " + text + "; must be > 0");
    *out = *x;
  };
  positive("--D", c.D, &t.scene.D_m);
  positive("--u0", c.u0, &t.u0_m_per_s);
  positive("--h0", c.h0, &t.scene.h0_m);
  positive("--L", c.L, &t.scene.L_m);
  if (const auto g = number("--gravity", c.gravity)) {
    if (!(*g >= 0.0)) v.Add("--gravity = " + c.gravity + "; must be >= 0 (m/s^2)");
    t.engine.gravity_m_per_s2 = {0.0, 0.0, -*g};
  }
  if (const auto mu = number("--base-friction", c.base_friction)) {
    if (!(*mu >= 0.0)) v.Add("--base-friction = " + c.base_friction + "; must be >= 0");
    t.friction.base = *mu;
  }
  if (const auto a = number("--arrival-fraction", c.arrival_fraction)) {
    if (!(*a > 0.0 && *a < 1.0)) v.Add("--arrival-fraction = " + c.arrival_fraction + "; must be in (0, 1)");
    t.arrival_fraction = *a;
  }
  if (!c.stiffness_rule.empty()) {
    const auto rule = dem::StiffnessRuleFromString(c.stiffness_rule);
    if (!rule)
      v.Add("--stiffness-rule = '" + c.stiffness_rule + "'; must be series, mean or constant");
    else
      t.engine.material.stiffness_rule = *rule;
  }
  if (const auto th = RequireIntegerOption("--threads", c.threads, 0, kMaxThreads, &v)) t.engine.threads = static_cast<int>(*th);
  if (const auto sd = RequireIntegerOption("--seed", c.seed, 0, 1'000'000'000'000LL, &v))
    t.scene.seed = static_cast<std::uint64_t>(*sd);
  v.ThrowIfAny();
  // The wave-front stations need room: say so in terms of --L (and --h0)
  // rather than through the test's internal settings.
  const double L_min =
      (t.first_station_distance_m + 2.0 * t.slab_half_width_m) / t.last_station_fraction;
  if (!(t.scene.L_m > L_min)) {
    char b[64];
    std::snprintf(b, sizeof b, "%.4g", L_min);
    v.Add("--L = " + (c.L.empty() ? FormatNumber(t.scene.L_m) : c.L) + "; must be > " + b +
          " m (room for the wave-front stations)");
  }
  v.ThrowIfAny();
  if (c.D.empty() && preset->shrink_D_for_n0) {
    impact::Preset rule;  // D = the preset's, reduced until n0 >= n_min(D) + margin
    rule.D_cap_m = preset->D_m;
    rule.D_over_h0 = 1e9;
    rule.shrink_D_for_n0 = true;
    t.scene.D_m = impact::PresetDiameter_m(rule, t.scene.h0_m, t.scene.L_m, t.scene.n0,
                                           t.scene.width_factor);
  }
  // Semantic rules of the test (porosity reachable, stations inside L, ...).
  v.Append(t.Validate());
  v.ThrowIfAny();
  return t;
}

nlohmann::json ConfinedResultJson(const impact::ConfinedTestConfig& t,
                                  const impact::ConfinedTestResult& r, const std::string& preset,
                                  double wall_s, bool series) {
  nlohmann::json j;
  j["um_impulse_m_per_s"] = r.um_impulse_m_per_s;
  j["um_impulse_std_error_m_per_s"] = r.um_impulse_std_error_m_per_s;
  j["um_front_m_per_s"] = r.front.um_m_per_s;
  j["um_front_std_error_m_per_s"] = r.front.um_std_error_m_per_s;
  j["agreement"] = {{"relative_difference", r.relative_difference},
                    {"difference_sigmas", r.difference_sigmas}};
  j["f_plateau_kN_per_m"] = r.f_plateau_kN_per_m;
  j["f_scatter_kN_per_m"] = r.f_scatter_kN_per_m;
  j["f_trend_kN_per_m"] = {r.f_line_begin_kN_per_m, r.f_line_end_kN_per_m};
  j["arrival_fraction"] = t.arrival_fraction;
  j["plateau_window_s"] = {r.window_begin_s, r.window_end_s};
  j["stations_x_m"] = r.station_x_m;
  j["arrival_s"] = r.arrival_s;
  j["front_t0_s"] = r.front.t0_s;
  j["front_residual_rms_s"] = r.front.residual_rms_s;
  j["chain_speed_m_per_s"] = r.chain_speed_m_per_s;
  j["particles"] = r.particles;
  j["porosity"] = r.porosity;
  j["n0"] = t.scene.n0;
  j["u0_m_per_s"] = t.u0_m_per_s;
  j["D_m"] = t.scene.D_m;
  j["h0_m"] = t.scene.h0_m;
  j["L_m"] = t.scene.L_m;
  j["preset"] = preset;
  j["seed"] = t.scene.seed;
  j["stiffness_rule"] = std::string(dem::ToString(t.engine.material.stiffness_rule));
  j["dt_s"] = r.time_step_s;
  j["steps"] = r.steps;
  j["simulated_s"] = r.simulated_s;
  j["wall_s"] = wall_s;
  j["packing_wall_s"] = r.packing_wall_s;
  if (series) j["f_series"] = {{"t_s", r.force_time_s}, {"f_kN_per_m", r.force_kN_per_m}};
  return j;
}

data::WaveSpeedResult ToWaveSpeedResult(const impact::ConfinedTestConfig& t,
                                        const impact::ConfinedTestResult& r,
                                        const std::string& preset, double wall_s) {
  data::WaveSpeedResult w;
  w.n0 = t.scene.n0;
  w.preset = preset;
  w.um_impulse_m_per_s = r.um_impulse_m_per_s;
  w.um_impulse_std_error_m_per_s = r.um_impulse_std_error_m_per_s;
  w.um_front_m_per_s = r.front.um_m_per_s;
  w.um_front_std_error_m_per_s = r.front.um_std_error_m_per_s;
  data::ConfigMap& m = w.measures;
  m["relative_difference"] = r.relative_difference;
  m["difference_sigmas"] = r.difference_sigmas;
  m["f_plateau_kN_per_m"] = r.f_plateau_kN_per_m;
  m["f_scatter_kN_per_m"] = r.f_scatter_kN_per_m;
  m["f_std_error_kN_per_m"] = r.f_std_error_kN_per_m;
  m["f_trend_begin_kN_per_m"] = r.f_line_begin_kN_per_m;
  m["f_trend_end_kN_per_m"] = r.f_line_end_kN_per_m;
  m["plateau_window_begin_s"] = r.window_begin_s;
  m["plateau_window_end_s"] = r.window_end_s;
  m["front_t0_s"] = r.front.t0_s;
  m["front_residual_rms_s"] = r.front.residual_rms_s;
  m["front_stations"] = static_cast<std::int64_t>(r.front.stations);
  m["chain_speed_m_per_s"] = r.chain_speed_m_per_s;
  m["particles"] = static_cast<std::int64_t>(r.particles);
  m["porosity"] = r.porosity;
  m["bulk_density_kg_per_m3"] = r.bulk_density_kg_per_m3;
  m["dt_s"] = r.time_step_s;
  m["steps"] = r.steps;
  m["simulated_s"] = r.simulated_s;
  m["packing_wall_s"] = r.packing_wall_s;
  m["wall_s"] = wall_s;
  data::ConfigMap& c = w.config;
  const auto& mat = t.engine.material;
  c["preset"] = preset;
  c["n0"] = t.scene.n0;
  c["u0_m_per_s"] = t.u0_m_per_s;
  c["D_m"] = t.scene.D_m;
  c["h0_m"] = t.scene.h0_m;
  c["L_m"] = t.scene.L_m;
  c["diameter_ratio"] = t.scene.diameter_ratio;
  c["rho_s_kg_per_m3"] = t.scene.rho_s_kg_per_m3;
  c["width_factor"] = t.scene.width_factor;
  c["seed"] = static_cast<std::int64_t>(t.scene.seed);
  c["threads"] = static_cast<std::int64_t>(t.engine.threads);
  c["friction.grain"] = t.friction.grain;
  c["friction.base"] = t.friction.base;
  c["friction.obstacle"] = t.friction.obstacle;
  c["gravity_z_m_per_s2"] = t.engine.gravity_m_per_s2.z;
  c["material.normal_stiffness_per_diameter_Pa"] = mat.normal_stiffness_per_diameter_Pa;
  c["material.shear_stiffness_per_diameter_Pa"] = mat.shear_stiffness_per_diameter_Pa;
  c["material.stiffness_rule"] = std::string(dem::ToString(mat.stiffness_rule));
  c["time_step_safety"] = t.engine.time_step_safety;
  c["arrival_fraction"] = t.arrival_fraction;
  c["station_count"] = static_cast<std::int64_t>(t.station_count);
  c["first_station_distance_m"] = t.first_station_distance_m;
  c["last_station_fraction"] = t.last_station_fraction;
  c["slab_half_width_m"] = t.slab_half_width_m;
  c["force_interval_s"] = t.force_interval_s;
  return w;
}

}  // namespace impactfit::pipeline
