#include "impactfit/pipeline/simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/data/dem_recorder.h"
#include "impactfit/dem/contact_law.h"
#include "impactfit/pipeline/run_record.h"
#include "impactfit/scene/packing.h"
#include "impactfit/scene/scene.h"

namespace impactfit::pipeline {

void SetCase(const data::CampaignCase& c, SimulationRequest* q) {
  q->id = c.id;
  q->tag = c.tag;
  q->h0_m = c.h0_m;
  q->alpha0_deg = c.alpha0_deg;
  q->u0_m_per_s = c.u0_m_per_s;
  q->n0 = c.n0;
  q->L_m = c.L_m;
}

SimulationPlan PlanSimulation(const SimulationRequest& request) {
  SimulationPlan plan;
  plan.request = request;
  Violations v;
  const impact::Preset* preset = impact::FindPreset(request.preset);
  if (preset == nullptr) {
    v.Add("--preset = '" + request.preset + "'; must be one of " + impact::PresetNames());
    preset = &impact::Presets().front();
  }
  plan.preset = *preset;
  scene::SceneConfig& s = plan.scene;
  s.h0_m = request.h0_m;
  s.alpha0_deg = request.alpha0_deg;
  s.L_m = request.effective_length && std::isfinite(request.h0_m) && request.h0_m > 0
               ? impact::PresetEffectiveLength_m(*preset, request.h0_m, request.L_m)
               : request.L_m;
  s.n0 = request.n0;
  s.seed = request.seed;
  if (request.width_factor) {
    if (!(std::isfinite(*request.width_factor) && *request.width_factor >= kMinWidthFactor &&
          *request.width_factor <= kMaxWidthFactor))
      v.Add("--width-factor = " + FormatNumber(*request.width_factor) + "; must be in [" +
            FormatNumber(kMinWidthFactor) + ", " + FormatNumber(kMaxWidthFactor) + "] (channel width / D)");
    else
      s.width_factor = *request.width_factor;
  }
  s.D_m = request.D_m ? *request.D_m
                      : impact::PresetDiameter_m(*preset, request.h0_m, s.L_m, request.n0,
                                                 s.width_factor);
  // With no --D, D follows from h0 (and L): a bad h0 is reported, not the D
  // derived from it.
  const bool derived_D_meaningless =
      !request.D_m && !(std::isfinite(request.h0_m) && request.h0_m > 0 &&
                        std::isfinite(request.L_m) && request.L_m > 0);
  for (const std::string& m : s.Validate())
    if (!(derived_D_meaningless && m.rfind("D = ", 0) == 0)) v.Add(m);

  impact::ImpactSettings& st = plan.settings;
  st.u0_m_per_s = request.u0_m_per_s;
  st.engine.time_step_safety = preset->time_step_safety;
  if (request.time_step_safety) {
    if (!(std::isfinite(*request.time_step_safety) && *request.time_step_safety > 0 &&
          *request.time_step_safety <= kMaxTimeStepSafety))
      v.Add("--time-step-safety = " + FormatNumber(*request.time_step_safety) + "; must be in (0, " +
            FormatNumber(kMaxTimeStepSafety) + "]");
    else
      st.engine.time_step_safety = *request.time_step_safety;
  }
  st.engine.output_interval_s = preset->output_interval_s;
  if (request.output_interval_s) {
    if (!(std::isfinite(*request.output_interval_s) && *request.output_interval_s > 0))
      v.Add("--output-interval = " + FormatNumber(*request.output_interval_s) +
            "; must be a finite number > 0 (s)");
    else
      st.engine.output_interval_s = *request.output_interval_s;
  }
  st.engine.max_overlap_fraction = preset->max_overlap_fraction;
  if (std::isfinite(s.D_m) && s.D_m > 0) st.engine.skin_m = preset->skin_over_D * s.D_m;
  st.engine.threads = request.threads;
  if (request.stiffness_rule) st.engine.material.stiffness_rule = *request.stiffness_rule;
  v.Append(st.Validate());
  v.Append(st.engine.Validate());
  if (request.threads < 0)
    v.Add("--threads = " + std::to_string(request.threads) + "; must be >= 0 (0: all cores)");

  dem::StopRules& r = plan.rules;
  r.at_rest_fraction = request.stop_at_rest ? preset->at_rest_fraction : 0.0;  // 0 disables the rule
  r.at_rest_duration_s = preset->at_rest_duration_s;
  if (request.t_end_s) {
    if (!(std::isfinite(*request.t_end_s) && *request.t_end_s > 0))
      v.Add("--t-end = " + FormatNumber(*request.t_end_s) + "; must be a finite number > 0 (s)");
    r.end_time_s = *request.t_end_s;
  } else {
    r.end_time_s = impact::PresetTimeLimit_s(*preset, request.u0_m_per_s, st.friction.base);
  }
  if (request.u_m_m_per_s && !(std::isfinite(*request.u_m_m_per_s) && *request.u_m_m_per_s > 0))
    v.Add("--um = " + FormatNumber(*request.u_m_m_per_s) + "; must be a finite number > 0 (m/s)");
  v.ThrowIfAny();
  // A grain must not cross a wall (or a neighbour) in one step: the engine
  // would miss the contact altogether (no force, the mass passes through the
  // obstacle). Refuse before running when u0 dt exceeds a fraction of the
  // smallest radius (outside the engine: normal runs are unchanged).
  const CostEstimate cost = EstimateCost(plan);
  const double r_min = 0.5 * plan.scene.MinDiameter_m();
  const double u0_max = kMaxStepTravelFraction * r_min / cost.dt_s;
  if (!(request.u0_m_per_s <= u0_max)) {
    char b[320];
    std::snprintf(b, sizeof b,
                  "u0 = %s; must be in (0, %.4g] m/s at this resolution (dt = %.4g s: a grain "
                  "would move more than %g of the smallest radius, %.4g m, per time step and "
                  "pass through the wall)",
                  FormatNumber(request.u0_m_per_s).c_str(), u0_max, cost.dt_s, kMaxStepTravelFraction,
                  r_min);
    throw InputError(b);
  }
  return plan;
}

CostEstimate EstimateCost(const SimulationPlan& plan) {
  CostEstimate c;
  const scene::SceneConfig& s = plan.scene;
  const dem::MaterialConfig& m = plan.settings.engine.material;
  c.particles = s.ExpectedParticleCount();
  const double r_min = 0.5 * s.MinDiameter_m(), r_max = 0.5 * s.MaxDiameter_m();
  const dem::StiffnessCoefficients k =
      dem::MakeStiffness(m.stiffness_rule, m.normal_stiffness_per_diameter_Pa, s.D_m);
  const double k_max = std::max({k.Evaluate(r_max, r_max), k.Evaluate(r_min, r_min), k.Evaluate(r_min, r_max)});
  const double m_min = s.rho_s_kg_per_m3 * 4.0 / 3.0 * std::numbers::pi * r_min * r_min * r_min;
  c.dt_s = plan.settings.engine.time_step_safety * std::sqrt(m_min / k_max);
  c.steps = plan.rules.end_time_s / c.dt_s;
  c.particle_steps = c.particles * c.steps;
  return c;
}

SimulationOutput RunSimulation(const SimulationPlan& plan, const impact::RunCallbacks& callbacks) {
  const auto start = std::chrono::steady_clock::now();
  const scene::PackingOptions packing_options;
  const scene::Scene sc = scene::BuildScene(plan.scene, packing_options);
  const double packing_wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  double ke0 = 0;
  for (double m : sc.Masses_kg()) ke0 += 0.5 * m * plan.settings.u0_m_per_s * plan.settings.u0_m_per_s;
  data::DemRecorder recorder(plan.scene.ChannelWidth_m(), ke0, impact::kObstacleWall, "base",
                             impact::kContactHeightProbe, impact::kCoordinationProbe);
  const impact::ImpactRunResult run =
      impact::RunImpact(sc, plan.settings, plan.rules, &recorder, callbacks);

  SimulationOutput out;
  data::Dataset& ds = out.dataset;
  const SimulationRequest& q = plan.request;
  ds.id = q.id;
  ds.source = data::DatasetSource::kDem;
  ds.inputs.h0_m = q.h0_m;
  ds.inputs.alpha0_deg = q.alpha0_deg;
  ds.inputs.u0_m_per_s = q.u0_m_per_s;
  ds.inputs.n0 = q.n0;
  ds.inputs.L_m = q.L_m;
  ds.inputs.width_m = plan.scene.ChannelWidth_m();
  ds.inputs.D_m = plan.scene.D_m;
  ds.inputs.rho_s_kg_per_m3 = plan.scene.rho_s_kg_per_m3;

  // Every input and setting, so that the run can be repeated exactly.
  data::ConfigMap& c = ds.config;
  const auto& e = plan.settings.engine;
  const auto& m = e.material;
  c["case_id"] = q.id;
  if (!q.tag.empty()) c["case_tag"] = q.tag;
  c["preset"] = plan.preset.name;
  c["h0_m"] = q.h0_m;
  c["alpha0_deg"] = q.alpha0_deg;
  c["u0_m_per_s"] = q.u0_m_per_s;
  c["n0"] = q.n0;
  c["L_m"] = q.L_m;
  // The length of mass actually simulated and the rule that gave it.
  c["effective_length_m"] = plan.scene.L_m;
  c["effective_length_rule"] =
      q.effective_length ? impact::PresetEffectiveLengthRule(plan.preset) + " (--effective-length)"
                         : std::string("off (whole mass)");
  c["D_m"] = plan.scene.D_m;
  c["D_source"] = std::string(q.D_m ? "--D" : "preset");
  c["diameter_ratio"] = plan.scene.diameter_ratio;
  c["rho_s_kg_per_m3"] = plan.scene.rho_s_kg_per_m3;
  c["seed"] = static_cast<std::int64_t>(plan.scene.seed);
  c["width_factor"] = plan.scene.width_factor;
  c["channel_width_m"] = plan.scene.ChannelWidth_m();
  c["obstacle_height_m"] = plan.scene.obstacle_height_m;
  c["confined"] = static_cast<std::int64_t>(plan.scene.confined ? 1 : 0);
  c["packing.inflation"] = packing_options.inflation;
  c["packing.insertion_margin"] = packing_options.insertion_margin;
  c["packing.max_iterations"] = packing_options.max_iterations;
  c["friction.grain"] = plan.settings.friction.grain;
  c["friction.base"] = plan.settings.friction.base;
  c["friction.obstacle"] = plan.settings.friction.obstacle;
  c["friction.side_walls"] = 0.0;
  c["coordination_radius_m"] = plan.settings.coordination_radius_m;
  c["coordination_upstream_m"] = plan.settings.coordination_upstream_m;
  c["material.normal_stiffness_per_diameter_Pa"] = m.normal_stiffness_per_diameter_Pa;
  c["material.shear_stiffness_per_diameter_Pa"] = m.shear_stiffness_per_diameter_Pa;
  c["material.stiffness_rule"] = std::string(dem::ToString(m.stiffness_rule));
  c["material.normal_restitution"] = m.normal_restitution;
  c["material.tangential_restitution"] = m.tangential_restitution;
  c["gravity_x_m_per_s2"] = e.gravity_m_per_s2.x;
  c["gravity_y_m_per_s2"] = e.gravity_m_per_s2.y;
  c["gravity_z_m_per_s2"] = e.gravity_m_per_s2.z;
  c["time_step_safety"] = e.time_step_safety;
  c["time_step_safety_source"] = std::string(q.time_step_safety ? "--time-step-safety" : "preset");
  c["dt_s"] = run.summary.time_step_s;
  c["skin_m"] = e.skin_m;
  c["reorder_every_rebuilds"] = static_cast<std::int64_t>(e.reorder_every_rebuilds);
  c["max_overlap_fraction"] = e.max_overlap_fraction;
  c["output_interval_s"] = e.output_interval_s;
  c["threads"] = static_cast<std::int64_t>(e.threads);
  c["end_time_s"] = plan.rules.end_time_s;
  c["end_time_source"] = std::string(q.t_end_s ? "--t-end" : "preset");
  c["at_rest_fraction"] = plan.rules.at_rest_fraction;
  c["at_rest_duration_s"] = plan.rules.at_rest_duration_s;
  c["stop_at_rest"] = static_cast<std::int64_t>(q.stop_at_rest ? 1 : 0);
  RunRecord record;
  record.stop_reason = run.summary.reason;
  // The time from which the mass was at rest (start of the at-rest window).
  if (run.summary.reason == dem::StopReason::kAtRest) record.t_rest_s = run.residual_from_s;
  record.u_m_m_per_s = q.u_m_m_per_s;
  record.u_m_source = q.u_m_source;
  WriteRunRecord(record, &ds);

  ds.series = recorder.series();
  if (!run.deposit_x_m.empty()) ds.deposit = data::DepositProfile{run.deposit_x_m, run.deposit_z_m};
  ds.h_res_m = run.h_res_m;
  data::InitialPacking p;
  for (const auto& g : run.initial) {
    p.positions_m.push_back({g.position_m.x, g.position_m.y, g.position_m.z});
    p.velocities_m_per_s.push_back(
        {g.velocity_m_per_s.x, g.velocity_m_per_s.y, g.velocity_m_per_s.z});
    p.radii_m.push_back(g.radius_m);
  }
  ds.packing = std::move(p);
  ds.final_state = data::ToParticleState(run.final_state, run.summary.time_s);

  SimulationSummary& s = out.summary;
  s.particles = run.particles;
  s.steps = run.summary.steps;
  s.dt_s = run.summary.time_step_s;
  s.wall_s = packing_wall_s + run.wall_s;
  s.ns_per_particle_step = run.ns_per_particle_step;
  s.pack_s = packing_wall_s;
  s.step_s = run.wall_s;
  s.step_ns_per_particle_step = run.ns_per_particle_step;
  s.threads = run.threads;
  s.stop_reason = run.summary.reason;
  s.stop_message = run.summary.message;
  s.f_res_kN_per_m = run.f_res_kN_per_m;
  s.h_res_m = run.h_res_m;
  s.porosity = sc.packing.porosity;
  if (const data::Channel* f = ds.series.Find(data::kForceChannel); f && !f->values.empty()) {
    const auto it = std::max_element(f->values.begin(), f->values.end());
    s.f_max_kN_per_m = *it;
    s.t_max_s = ds.series.t_s[static_cast<std::size_t>(it - f->values.begin())];
  }
  if (const data::Channel* a = ds.series.Find(data::kEnergyAuditChannel))
    for (double x : a->values) s.energy_audit_error = std::max(s.energy_audit_error, std::abs(x));

  data::ProvenanceStep step;
  step.step = "dem_run";
  step.parameters["particles"] = static_cast<std::int64_t>(s.particles);
  step.parameters["steps"] = s.steps;
  step.parameters["simulated_s"] = run.summary.time_s;
  step.parameters["steps_per_contact"] = run.summary.steps_per_contact;
  step.parameters["neighbour_rebuilds"] = run.summary.neighbour_rebuilds;
  step.parameters["packing_wall_s"] = packing_wall_s;
  step.parameters["packing_iterations"] = sc.packing.iterations;
  step.parameters["run_wall_s"] = run.wall_s;
  step.parameters["wall_s"] = s.wall_s;
  step.parameters["ns_per_particle_step"] = s.ns_per_particle_step;
  step.parameters["threads_used"] = static_cast<std::int64_t>(s.threads);
  step.parameters["stop_message"] = s.stop_message;
  step.parameters["residual_window_s"] = run.residual_window_s;
  step.parameters["f_res_kN_per_m"] = s.f_res_kN_per_m;
  step.parameters["f_max_kN_per_m"] = s.f_max_kN_per_m;
  step.parameters["t_max_s"] = s.t_max_s;
  step.parameters["energy_audit_error"] = s.energy_audit_error;
  ds.provenance.push_back(std::move(step));
  return out;
}

nlohmann::json SummaryJson(const SimulationSummary& s) {
  nlohmann::json j;
  j["particles"] = s.particles;
  j["steps"] = s.steps;
  j["dt_s"] = s.dt_s;
  j["wall_s"] = s.wall_s;
  j["ns_per_particle_step"] = s.ns_per_particle_step;
  j["pack_s"] = s.pack_s;
  j["step_s"] = s.step_s;
  j["step_ns_per_particle_step"] = s.step_ns_per_particle_step;
  j["threads"] = s.threads;
  j["stop_reason"] = std::string(dem::ToString(s.stop_reason));
  j["f_max_kN_per_m"] = s.f_max_kN_per_m;
  j["t_max_s"] = s.t_max_s;
  j["f_res_kN_per_m"] = s.f_res_kN_per_m;
  j["h_res_m"] = s.h_res_m;
  j["porosity"] = s.porosity;
  j["energy_audit_error"] = s.energy_audit_error;
  return j;
}

std::string ProgressLine(const impact::RunProgress& p) {
  const double pct = p.end_time_s > 0 ? 100.0 * p.time_s / p.end_time_s : 0.0;
  const double eta = p.time_s > 0 ? p.wall_s / p.time_s * std::max(0.0, p.end_time_s - p.time_s) : 0.0;
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "t = %.3f / %.3f s (%3.0f %%), ETA <= %.0f s, %zu particles, %.0f ns/particle-step",
                p.time_s, p.end_time_s, pct, eta, p.particles, p.ns_per_particle_step);
  return buf;
}

}  // namespace impactfit::pipeline
