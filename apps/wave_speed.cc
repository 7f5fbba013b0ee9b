// `impactfit wave-speed --n0 X`: the confined test (impact/confined_test.h),
// u_m from the linear impulse and from the front's arrival at stations.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "case_options.h"
#include "commands.h"
#include "impactfit/core/error.h"
#include "impactfit/dem/config.h"
#include "impactfit/impact/confined_test.h"

namespace impactfit::apps {
namespace {

// Resolution presets of the confined test. The prism must be long enough
// for the front to travel a measurable time before the reflection from the
// back returns (L/u_m ~ 0.1-0.2 s); h0 = 3 m as in T01.
struct WavePreset {
  const char* name;
  double D_m, h0_m, L_m;
};
constexpr WavePreset kPresets[] = {
    {"quick", 0.3, 3.0, 20.0},  // D/h0 = 0.1, ~4,800 grains at n0 = 0.45
    {"paper", 0.2, 3.0, 30.0},  // D/h0 = 0.067, ~16,000 grains at n0 = 0.45
};

struct WaveSpeedConfig {
  std::string n0, preset = "paper", stiffness_rule, D, u0 = "8", h0, L, threads = "0", seed = "1";
  std::string gravity, base_friction, arrival_fraction;
  bool json = false, quiet = false, series = false;
};

std::optional<double> Number(Violations& v, const std::string& option, const std::string& text) {
  return ParseOptionalNumber(option, text, &v);
}

std::optional<long long> Integer(Violations& v, const std::string& option, const std::string& text,
                                 long long lo, long long hi) {
  std::size_t used = 0;
  long long x = 0;
  try {
    x = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || x < lo || x > hi) {
    v.Add(option + " = '" + text + "'; must be an integer in [" + std::to_string(lo) + ", " +
          std::to_string(hi) + "]");
    return std::nullopt;
  }
  return x;
}

impact::ConfinedTestConfig Resolve(const WaveSpeedConfig& c) {
  Violations v;
  impact::ConfinedTestConfig t;
  const WavePreset* preset = nullptr;
  for (const auto& p : kPresets)
    if (c.preset == p.name) preset = &p;
  if (preset == nullptr) {
    v.Add("--preset = '" + c.preset + "'; must be quick or paper");
    preset = &kPresets[0];
  }
  t.scene.D_m = preset->D_m;
  t.scene.h0_m = preset->h0_m;
  t.scene.L_m = preset->L_m;
  const auto n0 = Number(v, "--n0", c.n0);
  if (n0) {
    if (!(*n0 > 0.0 && *n0 < 1.0))
      v.Add("--n0 = " + c.n0 + "; must be in (0, 1)");
    t.scene.n0 = *n0;
  }
  auto positive = [&](const std::string& option, const std::string& text, double* out) {
    const auto x = Number(v, option, text);
    if (!x) return;
    if (!(*x > 0.0)) v.Add(option + " = " + text + "; must be > 0");
    *out = *x;
  };
  positive("--D", c.D, &t.scene.D_m);
  positive("--u0", c.u0, &t.u0_m_per_s);
  positive("--h0", c.h0, &t.scene.h0_m);
  positive("--L", c.L, &t.scene.L_m);
  if (const auto g = Number(v, "--gravity", c.gravity)) {
    if (!(*g >= 0.0)) v.Add("--gravity = " + c.gravity + "; must be >= 0 (m/s^2)");
    t.engine.gravity_m_per_s2 = {0.0, 0.0, -*g};
  }
  if (const auto mu = Number(v, "--base-friction", c.base_friction)) {
    if (!(*mu >= 0.0)) v.Add("--base-friction = " + c.base_friction + "; must be >= 0");
    t.friction.base = *mu;
  }
  if (const auto a = Number(v, "--arrival-fraction", c.arrival_fraction)) {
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
  if (const auto th = Integer(v, "--threads", c.threads, 0, 256)) t.engine.threads = static_cast<int>(*th);
  if (const auto sd = Integer(v, "--seed", c.seed, 0, 1'000'000'000'000LL))
    t.scene.seed = static_cast<std::uint64_t>(*sd);
  v.ThrowIfAny();
  // Semantic rules of the test (porosity reachable, stations inside L, ...).
  for (auto& m : t.Validate()) v.Add(std::move(m));
  v.ThrowIfAny();
  return t;
}

int RunWaveSpeed(const WaveSpeedConfig& c) {
  const impact::ConfinedTestConfig t = Resolve(c);
  const auto start = std::chrono::steady_clock::now();
  auto last = start;
  impact::ConfinedProgress progress;
  if (!c.quiet) {
    std::cerr << "wave-speed: packing ~" << static_cast<long long>(t.scene.ExpectedParticleCount())
              << " grains (n0 = " << t.scene.n0 << ", D = " << t.scene.D_m << " m, L = "
              << t.scene.L_m << " m, h0 = " << t.scene.h0_m << " m)\n";
    progress = [&last](double t_s, double limit_s, std::size_t arrived, std::size_t stations,
                       std::size_t particles) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last).count() < 1.0) return;
      last = now;
      std::fprintf(stderr, "\rwave-speed: t = %.4f s (limit %.2f s), front at %zu/%zu stations, %zu particles",
                   t_s, limit_s, arrived, stations, particles);
    };
  }
  const impact::ConfinedTestResult r = impact::RunConfinedTest(t, progress);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!c.quiet) std::cerr << "\n";
  const std::string rule(dem::ToString(t.engine.material.stiffness_rule));
  if (c.json) {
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
    j["preset"] = c.preset;
    j["seed"] = t.scene.seed;
    j["stiffness_rule"] = rule;
    j["dt_s"] = r.time_step_s;
    j["steps"] = r.steps;
    j["simulated_s"] = r.simulated_s;
    j["wall_s"] = wall_s;
    j["packing_wall_s"] = r.packing_wall_s;
    if (c.series) j["f_series"] = {{"t_s", r.force_time_s}, {"f_kN_per_m", r.force_kN_per_m}};
    std::cout << j.dump(2) << '\n';
    return 0;
  }
  std::printf("confined test: n0 = %g (packing %.4f), u0 = %g m/s, D = %g m, h0 = %g m, L = %g m, "
              "%s stiffness, %zu particles\n",
              t.scene.n0, r.porosity, t.u0_m_per_s, t.scene.D_m, t.scene.h0_m, t.scene.L_m,
              rule.c_str(), r.particles);
  std::printf("  impulse: f_plateau = %.1f kN/m (scatter %.1f) over t = [%.4f, %.4f] s; "
              "trend line %.1f -> %.1f kN/m\n",
              r.f_plateau_kN_per_m, r.f_scatter_kN_per_m, r.window_begin_s, r.window_end_s,
              r.f_line_begin_kN_per_m, r.f_line_end_kN_per_m);
  std::printf("  u_m (impulse, f/(rho u0 h0)) = %.1f +- %.1f m/s\n", r.um_impulse_m_per_s,
              r.um_impulse_std_error_m_per_s);
  std::printf("  u_m (front arrival, %zu stations x = %.1f..%.1f m) = %.1f +- %.1f m/s\n",
              r.front.stations, r.station_x_m.front(), r.station_x_m.back(), r.front.um_m_per_s,
              r.front.um_std_error_m_per_s);
  std::printf("  agreement: impulse/front - 1 = %+.1f %% (%.1f combined std. errors)\n",
              100.0 * r.relative_difference, r.difference_sigmas);
  std::printf("  1D chain estimate D sqrt(k/m) = %.0f m/s; %lld steps of %.3g s, wall %.1f s\n",
              r.chain_speed_m_per_s, static_cast<long long>(r.steps), r.time_step_s, wall_s);
  return 0;
}

}  // namespace

void AddWaveSpeedCommand(CLI::App& app, Runner* runner) {
  auto cfg = std::make_shared<WaveSpeedConfig>();
  CLI::App* cmd = app.add_subcommand(
      "wave-speed", "Confined test: compression-wave velocity u_m (impulse and front arrival)");
  cmd->add_option("--n0", cfg->n0, "Porosity n0 [-], in (0, 1)")->required();
  cmd->add_option("--preset", cfg->preset,
                  "quick (D 0.3 m, L 20 m) or paper (D 0.2 m, L 30 m); h0 = 3 m (default paper)");
  cmd->add_option("--stiffness-rule", cfg->stiffness_rule,
                  "series, mean or constant (default: " +
                      std::string(dem::ToString(dem::MaterialConfig{}.stiffness_rule)) + ")");
  cmd->add_option("--D", cfg->D, "Mean grain diameter D [m] (overrides the preset)");
  cmd->add_option("--u0", cfg->u0, "Impact velocity u0 [m/s], > 0 (default 8, as in the reference impact T01)");
  cmd->add_option("--h0", cfg->h0, "Mass height h0 [m] (overrides the preset)");
  cmd->add_option("--L", cfg->L, "Mass length L [m] (overrides the preset)");
  cmd->add_option("--gravity", cfg->gravity, "Gravity [m/s^2], >= 0 (default 9.81, as in the impact)");
  cmd->add_option("--base-friction", cfg->base_friction,
                  "Base friction mu_b, >= 0 (default 0.3, as in the impact)");
  cmd->add_option("--arrival-fraction", cfg->arrival_fraction,
                  "A station is reached when its slab's mean velocity drops below this times u0, "
                  "in (0, 1) (default 0.5)");
  cmd->add_option("--threads", cfg->threads, "OpenMP threads, 0 = OpenMP's default");
  cmd->add_option("--seed", cfg->seed, "Packing seed (default 1)");
  cmd->add_flag("--json", cfg->json, "Print the result as JSON");
  cmd->add_flag("--quiet", cfg->quiet, "No progress on stderr");
  cmd->add_flag("--series", cfg->series, "With --json: include the f(t) record (key f_series)");
  cmd->callback([cfg, runner] { *runner = [cfg] { return RunWaveSpeed(*cfg); }; });
}

}  // namespace impactfit::apps
