#include "impactfit/pipeline/run_options.h"

namespace impactfit::pipeline {

void ApplyRunOptions(const RunOptions& o, SimulationRequest* q, Violations* v) {
  auto number = [v](const std::string& option, const std::string& text) {
    return ParseOptionalNumber(option, text, v);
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
  if (const auto t = ParseIntegerOption("--threads", o.threads, 0, kMaxThreads, v))
    q->threads = static_cast<int>(*t);
  if (const auto s = ParseIntegerOption("--seed", o.seed, 0, 1'000'000'000'000LL, v))
    q->seed = static_cast<std::uint64_t>(*s);
  if (!o.stiffness_rule.empty()) {
    q->stiffness_rule = dem::StiffnessRuleFromString(o.stiffness_rule);
    if (!q->stiffness_rule)
      v->Add("--stiffness-rule = '" + o.stiffness_rule + "'; must be series, mean or constant");
  }
}

}  // namespace impactfit::pipeline
