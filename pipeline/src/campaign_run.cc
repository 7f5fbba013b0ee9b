#include "impactfit/pipeline/campaign_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <set>
#include <sstream>
#include <thread>

#include "impactfit/core/duration.h"
#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/campaign_file.h"
#include "impactfit/data/dataset.h"
#include "impactfit/pipeline/confined_run.h"
#include "impactfit/pipeline/run_options.h"
#include "impactfit/pipeline/run_record.h"
#include "impactfit/scene/scene_config.h"

namespace impactfit::pipeline {
namespace {
namespace fs = std::filesystem;
using json = nlohmann::json;

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::optional<double> ProvenanceNumber(const data::Dataset& ds, const char* key) {
  for (const auto& p : ds.provenance) {
    const auto it = p.parameters.find(key);
    if (it != p.parameters.end())
      if (const auto* d = std::get_if<double>(&it->second)) return *d;
  }
  return std::nullopt;
}

// Removes the temporaries of dead processes only (a live one's is its own).
void RemoveStaleTemps(const fs::path& dir, const std::string& file) {
  data::RemoveStaleTemps(dir / file);
}

// The settings of a finished case that change its results, against this
// run's plan: "" when they agree, else "<option> = <stored> in <file>, this
// run gives <value>".
std::string ResumeMismatch(const data::Dataset& ds, const SimulationPlan& plan,
                           const std::string& file) {
  const data::ConfigMap& c = ds.config;
  auto text = [&c](const char* key) -> std::string {
    const auto it = c.find(key);
    if (it == c.end()) return "(none)";
    if (const auto* s = std::get_if<std::string>(&it->second)) return *s;
    if (const auto* i = std::get_if<std::int64_t>(&it->second)) return std::to_string(*i);
    return FormatNumber(std::get<double>(it->second));
  };
  auto number = [&c](const char* key) -> std::optional<double> {
    const auto it = c.find(key);
    if (it == c.end()) return std::nullopt;
    if (const auto* d = std::get_if<double>(&it->second)) return *d;
    if (const auto* i = std::get_if<std::int64_t>(&it->second)) return static_cast<double>(*i);
    return std::nullopt;
  };
  auto differs = [&](const char* key, double now) {
    const auto stored = number(key);
    return !stored || *stored != now;
  };
  auto say = [&](const std::string& option, const char* key, const std::string& now) {
    return option + " = " + text(key) + " in " + file + ", this run gives " + now;
  };
  const SimulationRequest& q = plan.request;
  if (text("preset") != plan.preset.name) return say("--preset", "preset", plan.preset.name);
  const std::pair<const char*, double> inputs[] = {{"h0_m", q.h0_m},
                                                   {"alpha0_deg", q.alpha0_deg},
                                                   {"u0_m_per_s", q.u0_m_per_s},
                                                   {"n0", q.n0},
                                                   {"L_m", q.L_m}};
  for (const auto& [key, now] : inputs)
    if (differs(key, now)) return say(std::string("the campaign row's ") + key, key, FormatNumber(now));
  if (differs("seed", static_cast<double>(plan.scene.seed)))
    return say("--seed", "seed", std::to_string(plan.scene.seed));
  if (differs("D_m", plan.scene.D_m)) return say("--D", "D_m", FormatNumber(plan.scene.D_m));
  const std::string rule(dem::ToString(plan.settings.engine.material.stiffness_rule));
  if (text("material.stiffness_rule") != rule)
    return say("--stiffness-rule", "material.stiffness_rule", rule);
  if (differs("time_step_safety", plan.settings.engine.time_step_safety))
    return say("--time-step-safety", "time_step_safety", FormatNumber(plan.settings.engine.time_step_safety));
  if (differs("output_interval_s", plan.settings.engine.output_interval_s))
    return say("--output-interval", "output_interval_s", FormatNumber(plan.settings.engine.output_interval_s));
  if (differs("width_factor", plan.scene.width_factor))
    return say("--width-factor", "width_factor", FormatNumber(plan.scene.width_factor));
  if (differs("end_time_s", plan.rules.end_time_s))
    return say("--t-end", "end_time_s", FormatNumber(plan.rules.end_time_s));
  if (differs("stop_at_rest", q.stop_at_rest ? 1.0 : 0.0))
    return say("--no-stop-at-rest (stop_at_rest)", "stop_at_rest", q.stop_at_rest ? "1" : "0");
  if (differs("effective_length_m", plan.scene.L_m))
    return say("--effective-length (effective_length_m)", "effective_length_m", FormatNumber(plan.scene.L_m));
  const bool stored_um = text("u_m_source") == "--um";
  if (q.u_m_m_per_s) {
    if (!stored_um || differs("u_m_m_per_s", *q.u_m_m_per_s))
      return say("--um", "u_m_m_per_s", FormatNumber(*q.u_m_m_per_s));
  } else if (stored_um) {
    return say("--um", "u_m_m_per_s", "none (a confined test)");
  }
  return "";
}


std::string Fixed(double v, int digits) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(digits);
  o << v;
  return o.str();
}

// The confined test's settings as stored in its file, minus the thread
// count (which does not change what is measured), to decide on --resume
// whether a stored result belongs to this campaign.
data::ConfigMap ComparableConfig(const impact::ConfinedTestConfig& t, const std::string& preset) {
  data::ConfigMap c = ToWaveSpeedResult(t, impact::ConfinedTestResult{}, preset, 0.0).config;
  c.erase("threads");
  return c;
}

std::string UmSource(const CampaignSetup& s, std::size_t k) {
  return "confined test n0=" + FormatNumber(s.confined[k].scene.n0) + " (impulse), preset " + s.preset +
         ", wave_speed/" + data::WaveSpeedFileName(s.confined[k].scene.n0);
}

json Opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
std::optional<double> OptFrom(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return std::nullopt;
  return it->get<double>();
}

}  // namespace

fs::path CampaignSetup::ConfinedFile(std::size_t k) const {
  return WaveDir() / data::WaveSpeedFileName(confined[k].scene.n0);
}

std::vector<data::CampaignCase> SelectCases(const std::vector<data::CampaignCase>& all,
                                            const std::string& cases,
                                            const fs::path& campaign_path, Violations* errors) {
  if (cases.empty()) return all;
  std::vector<data::CampaignCase> out;
  std::set<std::string> seen;
  for (const std::string& key : SplitList(cases)) {
    try {
      const data::CampaignCase& c = data::FindCase(all, key, campaign_path, "--cases");
      if (seen.insert(c.id).second) out.push_back(c);
    } catch (const InputError& e) {
      errors->Add(e.what());
    }
  }
  if (out.empty() && errors->empty()) errors->Add("--cases = '" + cases + "': no case named");
  return out;
}

CampaignSetup PrepareCampaign(const CampaignConfig& cfg, int mpi_ranks_per_node) {
  Violations v;
  CampaignSetup setup;
  setup.campaign_path = fs::path(cfg.file);
  setup.dir = fs::path(cfg.output);
  setup.resume = cfg.resume;
  setup.log = cfg.log;
  setup.cases = SelectCases(data::ReadCampaign(setup.campaign_path), cfg.cases,
                            setup.campaign_path, &v);
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  setup.cores = static_cast<int>(cores);
  setup.force_resume = cfg.force_resume;
  long long jobs = 0;
  const bool auto_jobs = cfg.jobs == "auto";
  if (auto_jobs) {
    jobs = 1;  // set below, once --threads is known
  } else {
    const auto n = RequireIntegerOption("--jobs", cfg.jobs, 1, kMaxThreads, &v, "auto or ");
    jobs = n ? *n : 1;
  }
  if (cfg.mpi && jobs != 1)
    v.Add("--jobs = '" + cfg.jobs + "'; must be 1 with --mpi (each rank runs one case at a time; "
          "start more ranks instead)");
  SimulationRequest base;
  ApplyRunOptions(cfg.run, &base, &v);
  if (auto_jobs && !cfg.mpi && mpi_ranks_per_node == 0) {
    if (!cfg.run.threads.empty()) {
      jobs = std::max(1, static_cast<int>(cores) / std::max(1, base.threads));
    } else {
      jobs = static_cast<long long>(cores);
      setup.auto_jobs = true;
      if (cores > 1) setup.wide_particles = cfg.wide_particles;
    }
  }
  setup.jobs = static_cast<int>(jobs);
  const int engines = mpi_ranks_per_node > 0 ? mpi_ranks_per_node : setup.jobs;
  if (cfg.run.threads.empty()) base.threads = std::max(1, static_cast<int>(cores) / engines);
  setup.threads = base.threads;
  setup.preset = base.preset;
  setup.user_um_m_per_s = base.u_m_m_per_s;
  v.ThrowIfAny();

  // Plan every task first: all input errors before any run.
  for (const auto& c : setup.cases) {
    SimulationRequest q = base;
    SetCase(c, &q);
    try {
      setup.plans.push_back(PlanSimulation(q));
      setup.costs.push_back(EstimateCost(setup.plans.back()));
      const bool wide = setup.wide_particles > 0 && setup.costs.back().particles >= setup.wide_particles;
      setup.wide.push_back(wide);
      if (wide) {
        SimulationPlan& p = setup.plans.back();
        p.request.threads = setup.jobs;
        p.settings.engine.threads = setup.jobs;
      }
    } catch (const InputError& e) {
      std::stringstream lines(e.what());
      std::string line;
      while (std::getline(lines, line)) v.Add("case " + c.id + ": " + line);
    }
  }
  // One confined test per porosity, at the campaign's preset, stiffness
  // rule, seed and threads (the rest as `wave-speed` defaults: u0 = 8 m/s).
  if (!setup.user_um_m_per_s) {
    std::set<double> porosities;
    for (const auto& c : setup.cases) porosities.insert(c.n0);
    if (!IsConfinedPreset(setup.preset)) {
      v.Add("--preset = '" + setup.preset + "': the confined test has no such preset (" +
            ConfinedPresetNames() + "); give --um M/S to skip it");
    } else {
      for (double n0 : porosities) {
        ConfinedTestOptions o;
        o.n0 = FormatNumber(n0);
        o.preset = setup.preset;
        o.stiffness_rule = cfg.run.stiffness_rule;
        o.threads = std::to_string(base.threads);
        o.seed = std::to_string(base.seed);
        try {
          setup.confined.push_back(ResolveConfinedTest(o));
        } catch (const InputError& e) {
          std::stringstream lines(e.what());
          std::string line;
          while (std::getline(lines, line))
            v.Add("confined test n0 = " + FormatNumber(n0) + ": " + line + " (or give --um M/S)");
        }
      }
    }
    for (const auto& c : setup.cases) {
      std::size_t k = 0;
      while (k < setup.confined.size() && setup.confined[k].scene.n0 != c.n0) ++k;
      setup.confined_of_case.push_back(k);
    }
  }
  v.ThrowIfAny();
  return setup;
}

std::string CampaignSetup::Runners() const {
  const std::string plain = std::to_string(jobs) + " job(s) x " + std::to_string(threads) + " thread(s)";
  if (!auto_jobs) return plain;
  const auto n_wide = static_cast<std::size_t>(std::count(wide.begin(), wide.end(), true));
  if (n_wide == 0) return "--jobs auto: " + plain;
  std::ostringstream o;
  o << "--jobs auto: " << n_wide << " case(s) of >= " << wide_particles << " grains one at a time x "
    << jobs << " thread(s), the others " << jobs << " at once x " << threads << " thread(s)";
  return o.str();
}

json ToJson(const TaskAssignment& a) {
  return {{"task", a.task}, {"u_m_m_per_s", Opt(a.u_m_m_per_s)}, {"u_m_source", a.u_m_source}};
}

TaskAssignment AssignmentFromJson(const json& j) {
  TaskAssignment a;
  a.task = j.at("task").get<std::size_t>();
  a.u_m_m_per_s = OptFrom(j, "u_m_m_per_s");
  a.u_m_source = j.at("u_m_source").get<std::string>();
  return a;
}

json ToJson(const TaskOutcome& o) {
  return {{"task", o.task},
          {"status", o.status},
          {"line", o.line},
          {"worker", o.worker},
          {"wall_s", Opt(o.wall_s)},
          {"f_max_kN_per_m", Opt(o.f_max_kN_per_m)},
          {"f_res_kN_per_m", Opt(o.f_res_kN_per_m)},
          {"um_impulse_m_per_s", Opt(o.um_impulse_m_per_s)},
          {"um_impulse_std_error_m_per_s", Opt(o.um_impulse_std_error_m_per_s)},
          {"um_front_m_per_s", Opt(o.um_front_m_per_s)},
          {"um_front_std_error_m_per_s", Opt(o.um_front_std_error_m_per_s)}};
}

TaskOutcome OutcomeFromJson(const json& j) {
  TaskOutcome o;
  o.task = j.at("task").get<std::size_t>();
  o.status = j.at("status").get<std::string>();
  o.line = j.at("line").get<std::string>();
  o.worker = j.at("worker").get<std::string>();
  o.wall_s = OptFrom(j, "wall_s");
  o.f_max_kN_per_m = OptFrom(j, "f_max_kN_per_m");
  o.f_res_kN_per_m = OptFrom(j, "f_res_kN_per_m");
  o.um_impulse_m_per_s = OptFrom(j, "um_impulse_m_per_s");
  o.um_impulse_std_error_m_per_s = OptFrom(j, "um_impulse_std_error_m_per_s");
  o.um_front_m_per_s = OptFrom(j, "um_front_m_per_s");
  o.um_front_std_error_m_per_s = OptFrom(j, "um_front_std_error_m_per_s");
  return o;
}

TaskOutcome RunTask(const CampaignSetup& setup, const TaskAssignment& a) {
  TaskOutcome o;
  o.task = a.task;
  if (setup.IsConfined(a.task)) {
    const impact::ConfinedTestConfig& t = setup.confined[a.task];
    const std::string label = "confined test n0 = " + FormatNumber(t.scene.n0);
    try {
      const auto start = std::chrono::steady_clock::now();
      const impact::ConfinedTestResult r = impact::RunConfinedTest(t);
      const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!(std::isfinite(r.um_impulse_m_per_s) && r.um_impulse_m_per_s > 0))
        throw std::runtime_error("u_m (impulse) = " + FormatNumber(r.um_impulse_m_per_s) + "; must be > 0");
      data::WriteWaveSpeedResult(setup.ConfinedFile(a.task), ToWaveSpeedResult(t, r, setup.preset, wall_s));
      o.status = "done";
      o.wall_s = wall_s;
      o.um_impulse_m_per_s = r.um_impulse_m_per_s;
      o.um_impulse_std_error_m_per_s = r.um_impulse_std_error_m_per_s;
      o.um_front_m_per_s = r.front.um_m_per_s;
      o.um_front_std_error_m_per_s = r.front.um_std_error_m_per_s;
      o.line = label + ": done, u_m = " + Fixed(r.um_impulse_m_per_s, 1) + " +- " +
               Fixed(r.um_impulse_std_error_m_per_s, 1) + " m/s (impulse), " +
               Fixed(r.front.um_m_per_s, 1) + " +- " + Fixed(r.front.um_std_error_m_per_s, 1) +
               " m/s (front), " + std::to_string(r.particles) + " particles, wall " +
               Fixed(wall_s, 1) + " s -> wave_speed/" + data::WaveSpeedFileName(t.scene.n0);
    } catch (const std::exception& e) {
      o.status = "failed";
      o.line = label + ": failed: " + e.what();
    }
    return o;
  }
  const std::size_t i = setup.CaseOf(a.task);
  const data::CampaignCase& c = setup.cases[i];
  try {
    SimulationPlan plan = setup.plans[i];
    if (a.u_m_m_per_s) {
      plan.request.u_m_m_per_s = a.u_m_m_per_s;
      plan.request.u_m_source = a.u_m_source;
    }
    const SimulationOutput out = RunSimulation(plan, {});
    data::WriteDataset(setup.CaseFile(i), out.dataset);
    const SimulationSummary& s = out.summary;
    o.status = s.stop_reason == dem::StopReason::kBlowUp ? "blow-up" : "done";
    std::ostringstream line;
    line << c.id << (c.tag.empty() ? "" : " (" + c.tag + ")") << ": " << o.status << ", "
         << dem::ToString(s.stop_reason) << " at " << static_cast<double>(s.steps) * s.dt_s << " s, " << s.particles
         << " particles, wall " << s.wall_s << " s; f_max = " << s.f_max_kN_per_m << " kN/m at "
         << s.t_max_s << " s, f_res = " << s.f_res_kN_per_m << " kN/m, h_res = " << s.h_res_m << " m";
    o.line = line.str();
    o.wall_s = s.wall_s;
    o.f_max_kN_per_m = s.f_max_kN_per_m;
    o.f_res_kN_per_m = s.f_res_kN_per_m;
  } catch (const std::exception& e) {
    o.status = "failed";
    o.line = c.id + ": failed: " + e.what();
  }
  return o;
}

CampaignLedger::CampaignLedger(const CampaignSetup& setup, const std::string& runners)
    : setup_(setup), log_(*setup.log) {
  const fs::path& dir = setup.dir;
  data::CheckOutputFolder("-o", dir);
  if (data::SameFile(setup.campaign_path, dir / "index.csv"))
    throw InputError("-o = '" + dir.string() + "': its index.csv is the campaign file " +
                     setup.campaign_path.string() + "; choose another folder");
  lock_ = std::make_unique<data::FolderLock>(dir, "-o");  // creates the folder
  if (!lock_->stale_owner().empty())
    log_ << "note: took over the stale lock of " << lock_->stale_owner()
         << " (no longer running)\n";
  std::error_code ec;
  if (!setup.confined.empty()) {
    fs::create_directories(setup.WaveDir(), ec);
    if (!fs::is_directory(setup.WaveDir()))
      throw InputError("-o = " + dir.string() + ": cannot create " + setup.WaveDir().string());
  }

  std::vector<TaskQueue::Task> tasks(setup.TaskCount());
  std::vector<bool> pending(setup.TaskCount(), true);
  um_.assign(setup.confined.size(), std::nullopt);
  std::size_t confined_complete = 0, cases_complete = 0;
  for (std::size_t k = 0; k < setup.confined.size(); ++k) {
    tasks[k].group = 0;
    data::WaveSpeedIndexRow& w = wave_rows_.emplace_back();
    w.n0 = setup.confined[k].scene.n0;
    w.preset = setup.preset;
    w.status = "pending";
    w.file = data::WaveSpeedFileName(w.n0);
    const fs::path path = setup.ConfinedFile(k);
    if (setup.resume && fs::exists(path)) {
      try {
        const data::WaveSpeedResult r = data::ReadWaveSpeedResult(path);
        data::ConfigMap stored = r.config;
        stored.erase("threads");
        if (stored == ComparableConfig(setup.confined[k], setup.preset)) {
          w.status = "complete";
          w.um_impulse_m_per_s = r.um_impulse_m_per_s;
          w.um_impulse_std_error_m_per_s = r.um_impulse_std_error_m_per_s;
          w.um_front_m_per_s = r.um_front_m_per_s;
          w.um_front_std_error_m_per_s = r.um_front_std_error_m_per_s;
          if (const auto it = r.measures.find("wall_s"); it != r.measures.end())
            if (const double* x = std::get_if<double>(&it->second)) w.wall_s = *x;
          um_[k] = r.um_impulse_m_per_s;
          pending[k] = false;
          ++confined_complete;
        } else {
          log_ << "confined test n0 = " << FormatNumber(w.n0)
               << ": the stored result has other settings; run again\n";
        }
      } catch (const InputError& e) {
        log_ << "confined test n0 = " << FormatNumber(w.n0) << ": " << e.what() << "; run again\n";
      }
    }
    if (pending[k]) RemoveStaleTemps(setup.WaveDir(), w.file);
  }
  for (std::size_t i = 0; i < setup.cases.size(); ++i) {
    const std::size_t t = setup.confined.size() + i;
    tasks[t].cost = setup.costs[i].particle_steps;
    tasks[t].group = setup.wide[i] ? 1 : 2;  // the wide cases first (--jobs auto)
    if (!setup.confined.empty()) tasks[t].prerequisite = setup.confined_of_case[i];
    data::CampaignIndexRow& row = rows_.emplace_back();
    row.inputs = setup.cases[i];
    row.file = setup.cases[i].id + ".h5";
    row.status = "pending";
    const fs::path path = setup.CaseFile(i);
    if (setup.resume && data::IsCompleteDataset(path)) {
      row.status = "complete";
      std::optional<data::Dataset> read;
      try {
        read = data::ReadDataset(path);
      } catch (const std::exception&) {
        row.status = "pending";
      }
      if (read && !setup.force_resume) {
        const std::string why = ResumeMismatch(*read, setup.plans[i], row.file);
        if (!why.empty())
          throw InputError("--resume: " + why +
                           "; resume with the options of the finished cases, give "
                           "--force-resume to keep them anyway, or choose another -o");
      }
      if (read) {
        const data::Dataset& ds = *read;
        row.wall_s = ProvenanceNumber(ds, "wall_s");
        row.f_max_kN_per_m = ProvenanceNumber(ds, "f_max_kN_per_m");
        row.f_res_kN_per_m = ProvenanceNumber(ds, "f_res_kN_per_m");
        if (ReadRunRecord(ds).BlewUp()) row.status = "pending";  // run it again
      }
    }
    if (row.status == "pending") {
      RemoveStaleTemps(dir, row.file);
    } else {
      pending[t] = false;
      ++cases_complete;
    }
  }
  for (std::size_t i = 0; i < setup.cases.size(); ++i)
    if (pending[setup.confined.size() + i]) work_to_run_ += setup.costs[i].particle_steps;
  queue_.emplace(std::move(tasks), pending);
  to_run_ = queue_->pending();
  start_ = std::chrono::steady_clock::now();

  if (setup.user_um_m_per_s) {
    log_ << "u_m = " << FormatNumber(*setup.user_um_m_per_s)
         << " m/s from --um for every case; no confined test\n";
  } else {
    log_ << "confined tests (preset " << setup.preset << "): " << setup.confined.size()
         << " porosit" << (setup.confined.size() == 1 ? "y" : "ies") << ", " << confined_complete
         << " already complete, " << (setup.confined.size() - confined_complete) << " to run\n";
  }
  log_ << "campaign " << setup.campaign_path.filename().string() << ": " << setup.cases.size()
       << " cases, " << cases_complete << " already complete, "
       << (setup.cases.size() - cases_complete) << " to run; preset " << setup.preset << ", "
       << runners << "\n";
  // The schedule's head and tail: largest first by estimated particles x steps.
  std::vector<std::size_t> order;
  for (std::size_t t : queue_->order())
    if (!setup.IsConfined(t)) order.push_back(setup.CaseOf(t));
  if (order.size() > 1) {
    auto item = [&](std::size_t i) {
      std::ostringstream o;
      o.precision(2);
      o << setup.cases[i].id << " " << setup.costs[i].particle_steps;
      return o.str();
    };
    log_ << "schedule (estimated particles x steps, largest first): ";
    for (std::size_t k = 0; k < std::min<std::size_t>(3, order.size() - 1); ++k)
      log_ << item(order[k]) << ", ";
    log_ << (order.size() > 4 ? "..., " : "") << item(order.back()) << "\n";
  }
  log_ << std::flush;
  WriteIndexes();
}

TaskQueue::Kind CampaignLedger::Next(TaskAssignment* a) {
  const TaskQueue::Next n = queue_->Take();
  if (n.kind != TaskQueue::Kind::kRun) return n.kind;
  a->task = n.task;
  a->u_m_m_per_s.reset();
  a->u_m_source.clear();
  if (setup_.IsConfined(n.task)) {
    wave_rows_[n.task].status = "running";
  } else {
    const std::size_t i = setup_.CaseOf(n.task);
    rows_[i].status = "running";
    if (!setup_.confined.empty()) {
      const std::size_t k = setup_.confined_of_case[i];
      a->u_m_m_per_s = um_[k];
      a->u_m_source = UmSource(setup_, k);
    }
  }
  return n.kind;
}

void CampaignLedger::Print(const std::string& line, const std::string& worker) {
  ++finished_;
  std::string eta;
  if (finished_ < to_run_ && work_done_ > 0 && work_to_run_ > work_done_) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    eta = "; ETA " + FormatDuration(elapsed * (work_to_run_ - work_done_) / work_done_);
  }
  log_ << "[" << finished_ << "/" << to_run_ << "] " << line
       << (worker.empty() ? "" : " [" + worker + "]") << eta << '\n'
       << std::flush;
}

void CampaignLedger::Record(const TaskOutcome& o) {
  const bool ok = o.status == "done";
  if (setup_.IsConfined(o.task)) {
    data::WaveSpeedIndexRow& w = wave_rows_[o.task];
    w.status = o.status;
    w.um_impulse_m_per_s = o.um_impulse_m_per_s;
    w.um_impulse_std_error_m_per_s = o.um_impulse_std_error_m_per_s;
    w.um_front_m_per_s = o.um_front_m_per_s;
    w.um_front_std_error_m_per_s = o.um_front_std_error_m_per_s;
    w.wall_s = o.wall_s;
    if (ok) um_[o.task] = o.um_impulse_m_per_s;
    if (!ok) failures_.push_back("confined test n0 = " + FormatNumber(w.n0));
  } else {
    data::CampaignIndexRow& row = rows_[setup_.CaseOf(o.task)];
    work_done_ += setup_.costs[setup_.CaseOf(o.task)].particle_steps;
    row.status = o.status;
    row.wall_s = o.wall_s;
    row.f_max_kN_per_m = o.f_max_kN_per_m;
    row.f_res_kN_per_m = o.f_res_kN_per_m;
    if (!ok) failures_.push_back(row.inputs.id + " (" + o.status + ")");
  }
  Print(o.line, o.worker);
  for (std::size_t t : queue_->Finish(o.task, ok)) {
    data::CampaignIndexRow& row = rows_[setup_.CaseOf(t)];
    row.status = "failed";
    const std::string n0 = FormatNumber(row.inputs.n0);
    failures_.push_back(row.inputs.id + " (not run: confined test n0 = " + n0 + " failed)");
    Print(row.inputs.id + ": failed: not run, the confined test for n0 = " + n0 +
              " failed (give --um M/S to run without it)",
          "");
  }
  WriteIndexes();
}

void CampaignLedger::WriteIndexes() {
  try {
    data::WriteCampaignIndex(setup_.dir / "index.csv", rows_);
    if (!wave_rows_.empty()) data::WriteWaveSpeedIndex(setup_.WaveDir() / "index.csv", wave_rows_);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    ++index_errors_;
  }
}

int CampaignLedger::Finish() {
  const fs::path index = setup_.dir / "index.csv";
  log_ << "index: " << index.string() << "\n";
  if (!wave_rows_.empty())
    log_ << "confined tests: " << (setup_.WaveDir() / "index.csv").string() << "\n";
  log_ << std::flush;
  if (failures_.empty() && index_errors_ == 0) return 0;
  std::string list;
  for (const auto& f : failures_) list += (list.empty() ? "" : ", ") + f;
  if (!failures_.empty())
    std::cerr << "error: " << failures_.size() << " task(s) failed or blew up: " << list << "; see "
              << index.string() << '\n';
  if (index_errors_ > 0) std::cerr << "error: " << index_errors_ << " index write(s) failed\n";
  return 1;
}

}  // namespace impactfit::pipeline
