// `impactfit wave-speed --n0 X`: the confined test (impact/confined_test.h),
// u_m from the linear impulse and from the front's arrival at stations. The
// presets, option parsing and JSON are shared with `campaign` (confined_run.h).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "commands.h"
#include "report.h"
#include "impactfit/pipeline/confined_run.h"
#include "impactfit/dem/config.h"
#include "impactfit/impact/confined_test.h"

namespace impactfit::apps {
using namespace impactfit::pipeline;  // the steps these options drive
namespace {

struct WaveSpeedConfig {
  ConfinedTestOptions test;
  bool json = false, quiet = false, series = false;  // --quiet: report.h
};

int RunWaveSpeed(const WaveSpeedConfig& c) {
  const impact::ConfinedTestConfig t = ResolveConfinedTest(c.test);
  const auto start = std::chrono::steady_clock::now();
  auto last = start;
  impact::ConfinedProgress progress;
  // A progress line rewritten in place (\r) only on a terminal; elsewhere
  // (a log file, a pipe) one line per update.
  const bool tty = ::isatty(2) != 0;
  if (!c.quiet) {
    std::cerr << "wave-speed: packing ~" << static_cast<long long>(t.scene.ExpectedParticleCount())
              << " grains (n0 = " << t.scene.n0 << ", D = " << t.scene.D_m << " m, L = "
              << t.scene.L_m << " m, h0 = " << t.scene.h0_m << " m)\n";
    progress = [&last, tty](double t_s, double limit_s, std::size_t arrived, std::size_t stations,
                       std::size_t particles) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last).count() < 1.0) return;
      last = now;
      std::fprintf(stderr, "%swave-speed: t = %.4f s (limit %.2f s), front at %zu/%zu stations, %zu particles%s",
                   tty ? "\r" : "", t_s, limit_s, arrived, stations, particles, tty ? "" : "\n");
    };
  }
  const impact::ConfinedTestResult r = impact::RunConfinedTest(t, progress);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!c.quiet && tty) std::cerr << "\n";
  const std::string rule(dem::ToString(t.engine.material.stiffness_rule));
  if (c.json) {
    const nlohmann::json j = ConfinedResultJson(t, r, c.test.preset, wall_s, c.series);
    std::cout << j.dump(2) << '\n';
    return 0;
  }
  if (c.quiet) return 0;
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
  cmd->add_option("--n0", cfg->test.n0, "Porosity n0 [-], in (0, 1)")->required();
  cmd->add_option("--preset", cfg->test.preset,
                  "quick (D 0.3 m, L 20 m; the default, as for every command) or paper (D 0.2 m, "
                  "L 30 m); h0 = 3 m");
  cmd->add_option("--stiffness-rule", cfg->test.stiffness_rule,
                  "series, mean or constant (default: " +
                      std::string(dem::ToString(dem::MaterialConfig{}.stiffness_rule)) + ")");
  cmd->add_option("--D", cfg->test.D, "Mean grain diameter D [m] (overrides the preset)");
  cmd->add_option("--u0", cfg->test.u0, "Impact velocity u0 [m/s], > 0 (default 8, as in the reference impact T01)");
  cmd->add_option("--h0", cfg->test.h0, "Mass height h0 [m] (overrides the preset)");
  cmd->add_option("--L", cfg->test.L, "Mass length L [m] (overrides the preset)");
  cmd->add_option("--gravity", cfg->test.gravity, "Gravity [m/s^2], >= 0 (default 9.81, as in the impact)");
  cmd->add_option("--base-friction", cfg->test.base_friction,
                  "Base friction mu_b, >= 0 (default 0.3, as in the impact)");
  cmd->add_option("--arrival-fraction", cfg->test.arrival_fraction,
                  "A station is reached when its slab's mean velocity drops below this times u0, "
                  "in (0, 1) (default 0.5)");
  cmd->add_option("--threads", cfg->test.threads, "OpenMP threads, 0 = OpenMP's default");
  cmd->add_option("--seed", cfg->test.seed, "Packing seed (default 1)");
  cmd->add_flag("--json", cfg->json, "Print the result as JSON");
  AddQuietFlag(cmd, &cfg->quiet);
  cmd->add_flag("--series", cfg->series, "With --json: include the f(t) record (key f_series)");
  cmd->callback([cfg, runner] { *runner = [cfg] { return RunWaveSpeed(*cfg); }; });
}

}  // namespace impactfit::apps
