#include "sim_options.h"

#include <charconv>
#include <cmath>

#include "case_options.h"
#include "impactfit/core/error.h"

namespace impactfit::apps {

void AddRunOptions(CLI::App* cmd, RunOptions* o) {
  cmd->add_option("--preset", o->preset,
                  "Resolution and numerics: " + impact::PresetNames() + " (default quick)");
  cmd->add_option("--D", o->D, "Mean grain diameter [m] (overrides the preset)");
  cmd->add_option("--stiffness-rule", o->stiffness_rule,
                  "Contact stiffness rule: series, mean or constant (default series)");
  cmd->add_option("--t-end", o->t_end, "Time limit [s] (default: the preset's rule)");
  cmd->add_option("--output-interval", o->output_interval,
                  "Recording interval [s]: each sample averages this interval (default: the preset's)");
  std::string safeties;
  for (const impact::Preset& p : impact::Presets())
    safeties += (safeties.empty() ? "" : ", ") + p.name + " " + scene::FormatNumber(p.time_step_safety);
  cmd->add_option("--time-step-safety", o->time_step_safety,
                  "Time-step safety factor, dt = factor x sqrt(m_min/k_max), in (0, 0.5] "
                  "(default: the preset's, " + safeties + "); impact runs only, not the confined tests");
  cmd->add_option("--threads", o->threads, "OpenMP threads per run, in [0, 1024] (0: all cores)");
  cmd->add_option("--seed", o->seed, "Packing seed (default 1)");
  cmd->add_option("--um", o->um,
                  "Measured compression-wave velocity u_m [m/s], recorded in the dataset");
  cmd->add_option("--width-factor", o->width_factor,
                  "Channel width b = factor x D, in [" + scene::FormatNumber(kMinWidthFactor) + ", " +
                      scene::FormatNumber(kMaxWidthFactor) +
                      "] (default 8, the paper's; narrower is an economy, docs/economy.md, "
                      "Scene economy)");
  cmd->add_flag("--no-stop-at-rest", o->no_stop_at_rest,
                "Run to the time limit even once the mass is at rest (default: stop at rest)");
  cmd->add_flag("--effective-length", o->effective_length,
                "Simulate only the front min(L, 30 h0) of a long mass (opt-in economy; "
                "docs/economy.md, Scene economy)");
}

void ApplyRunOptions(const RunOptions& o, SimulationRequest* q, Violations* v) {
  auto number = [v](const std::string& option, const std::string& text) {
    return ParseOptionalNumber(option, text, v);
  };
  auto integer = [v](const std::string& option, const std::string& text, long long lo,
                     long long hi) -> std::optional<long long> {
    if (text.empty()) return std::nullopt;
    long long x = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), x);
    if (r.ec != std::errc() || r.ptr != text.data() + text.size() || x < lo || x > hi) {
      v->Add(option + " = '" + text + "': must be an integer in [" + std::to_string(lo) + ", " +
             std::to_string(hi) + "]");
      return std::nullopt;
    }
    return x;
  };
  q->preset = o.preset;
  q->stop_at_rest = !o.no_stop_at_rest;
  q->effective_length = o.effective_length;
  q->D_m = number("--D", o.D);
  q->t_end_s = number("--t-end", o.t_end);
  q->output_interval_s = number("--output-interval", o.output_interval);
  q->time_step_safety = number("--time-step-safety", o.time_step_safety);
  q->width_factor = number("--width-factor", o.width_factor);
  q->u_m_m_per_s = number("--um", o.um);
  if (q->u_m_m_per_s) q->u_m_source = "--um";
  if (const auto t = integer("--threads", o.threads, 0, kMaxThreads))
    q->threads = static_cast<int>(*t);
  if (const auto s = integer("--seed", o.seed, 0, 1'000'000'000'000LL))
    q->seed = static_cast<std::uint64_t>(*s);
  if (!o.stiffness_rule.empty()) {
    q->stiffness_rule = dem::StiffnessRuleFromString(o.stiffness_rule);
    if (!q->stiffness_rule)
      v->Add("--stiffness-rule = '" + o.stiffness_rule + "'; must be series, mean or constant");
  }
}

}  // namespace impactfit::apps
