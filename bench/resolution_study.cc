#include "resolution_study.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <variant>

#include "impactfit/pipeline/campaign_schedule.h"
#include "impactfit/pipeline/feature_sources.h"
#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/campaign_file.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/dataset.h"
#include "impactfit/data/paths.h"
#include "impactfit/data/text_table.h"
#include "impactfit/impact/presets.h"
#include "resolution_table.h"
#include "impactfit/pipeline/run_record.h"
#include "impactfit/pipeline/simulation.h"

namespace impactfit::bench {
namespace fs = std::filesystem;
namespace {

std::string Duration(double s) {
  if (s < 120) return Printf("%.0f s", s);
  if (s < 7200) return Printf("%.0f s (%.1f min)", s, s / 60);
  return Printf("%.0f s (%.2f h)", s, s / 3600);
}

// A case of the study: its name and the campaign row it is (or its inputs).
struct StudyCase {
  std::string name;
  data::CampaignCase inputs;
  std::string row_label;  // "C23, T01", or "not a paper80 row"
};

const char* kKnownCases = "T01, high, low";

bool SameInputs(const data::CampaignCase& a, const data::CampaignCase& b) {
  return a.h0_m == b.h0_m && a.alpha0_deg == b.alpha0_deg && a.L_m == b.L_m && a.n0 == b.n0 &&
         a.u0_m_per_s == b.u0_m_per_s;
}

// T01 from the campaign file, and its high- and low-energy variants.
std::vector<StudyCase> ResolveCases(const std::vector<std::string>& names, const fs::path& path) {
  const std::vector<data::CampaignCase> rows = data::ReadCampaign(path);
  const data::CampaignCase& t01 = data::FindCase(rows, "T01", path);
  std::vector<StudyCase> out;
  for (const std::string& name : names) {
    StudyCase c;
    c.name = name;
    c.inputs = t01;
    if (name == "high") {
      c.inputs.alpha0_deg = 90;
      c.inputs.u0_m_per_s = 12;
    } else if (name == "low") {
      c.inputs.u0_m_per_s = 2;
    }
    const auto row = std::find_if(rows.begin(), rows.end(), [&c](const data::CampaignCase& r) {
      return SameInputs(r, c.inputs);
    });
    if (row != rows.end()) {
      c.inputs = *row;
      c.row_label = row->id + (row->tag.empty() ? "" : ", " + row->tag);
    } else {
      c.inputs.id = "explicit";
      c.inputs.tag.clear();
      c.row_label = "not a row of " + path.filename().string();
    }
    out.push_back(std::move(c));
  }
  return out;
}

struct StudyRun {
  std::size_t case_index = 0;
  std::string preset = "paper";
  double d_over_h0 = 0, D_m = 0, safety = 0;
  std::uint64_t seed = 0;
  std::string name;  // file stem
  fs::path file;
  pipeline::SimulationPlan plan;
  pipeline::CostEstimate cost;
  std::string status;  // "resumed", "done", "failed: ..."
};

std::string Describe(const StudyCase& c, const StudyRun& r) {
  return c.name + (r.preset == "paper" ? "" : " " + r.preset) + " D/h0 " + SettingLabel(r.d_over_h0) + " safety " + SettingLabel(r.safety) +
         " seed " + std::to_string(r.seed);
}

double NumberOf(const data::ConfigMap& m, const std::string& key) {
  const auto it = m.find(key);
  if (it == m.end()) return std::nan("");
  if (const double* d = std::get_if<double>(&it->second)) return *d;
  if (const std::int64_t* i = std::get_if<std::int64_t>(&it->second)) return static_cast<double>(*i);
  return std::nan("");
}

bool Close(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); }

// Why a complete dataset is not the run planned (empty: it is).
std::string SettingsMismatch(const data::Dataset& ds, const pipeline::SimulationPlan& plan) {
  std::string why;
  auto check = [&](const char* key, double want) {
    const double have = NumberOf(ds.config, key);
    if (!Close(have, want))
      why += std::string(why.empty() ? "" : ", ") + key + " " + FormatNumber(have) +
             " (wanted " + FormatNumber(want) + ")";
  };
  check("D_m", plan.scene.D_m);
  check("time_step_safety", plan.settings.engine.time_step_safety);
  check("seed", static_cast<double>(plan.scene.seed));
  check("end_time_s", plan.rules.end_time_s);
  check("u0_m_per_s", plan.request.u0_m_per_s);
  check("alpha0_deg", plan.request.alpha0_deg);
  return why;
}

// What the table needs of one finished run, read back from its dataset.
struct ReadBack {
  bool ok = false;
  std::string problem;
  std::string stop_reason;
  bool blew_up = false;
  double particles = 0, steps = 0, dt_s = 0, wall_s = 0, ns_per_particle_step = 0;
  std::vector<double> t_s, f_kN_per_m;
  double f_max_raw = std::nan(""), t_max_raw = std::nan("");
  fit::CaseFeatures features;
  bool have_features = false;
  std::string features_problem;
  double impulse_window_s = std::nan("");
};

ReadBack ReadRun(const StudyRun& r, const pipeline::ExtractionSettings& settings) {
  ReadBack m;
  try {
    const data::Dataset ds = data::ReadDataset(r.file);
    m.stop_reason = ds.stop_reason;
    m.blew_up = pipeline::ReadRunRecord(ds).BlewUp();
    for (const auto& p : ds.provenance) {
      if (p.step != "dem_run") continue;
      m.particles = NumberOf(p.parameters, "particles");
      m.steps = NumberOf(p.parameters, "steps");
      m.wall_s = NumberOf(p.parameters, "wall_s");
      m.ns_per_particle_step = NumberOf(p.parameters, "ns_per_particle_step");
    }
    m.dt_s = NumberOf(ds.config, "dt_s");
    m.t_s = ds.series.t_s;
    if (const data::Channel* f = ds.series.Find(data::kForceChannel); f && f->components == 1) {
      m.f_kN_per_m = f->values;
      if (!m.f_kN_per_m.empty()) {
        const auto it = std::max_element(m.f_kN_per_m.begin(), m.f_kN_per_m.end());
        m.f_max_raw = *it;
        m.t_max_raw = m.t_s[static_cast<std::size_t>(it - m.f_kN_per_m.begin())];
      }
    }
    m.ok = true;
  } catch (const std::exception& e) {
    m.problem = e.what();
    return m;
  }
  if (m.blew_up) {
    m.features_problem = "the run blew up; no quantity is used";
    return m;
  }
  try {
    m.features = pipeline::ExtractDatasetFeatures(r.file, settings);
    m.have_features = true;
  } catch (const std::exception& e) {
    m.features_problem = e.what();
  }
  return m;
}

// Trapezoidal integral of f over [t_0, t_end] (t_end inside the record).
double ImpulseTo(const std::vector<double>& t, const std::vector<double>& f, double t_end) {
  double sum = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (t[i - 1] >= t_end) break;
    const double t1 = std::min(t[i], t_end);
    const double f1 = t[i] <= t_end ? f[i] : f[i - 1] + (f[i] - f[i - 1]) * (t1 - t[i - 1]) / (t[i] - t[i - 1]);
    sum += 0.5 * (f[i - 1] + f1) * (t1 - t[i - 1]);
  }
  return sum;
}

const fit::Measured* FeatureOf(const fit::CaseFeatures& f, Quantity q) {
  switch (q) {
    case Quantity::kFMax: return &f.f_p_kN_per_m;
    case Quantity::kTp: return &f.t_p_s;
    case Quantity::kPeriod: return &f.period_s;
    case Quantity::kFRes: return &f.f_res_kN_per_m;
    case Quantity::kHRes: return &f.h_res_m;
    case Quantity::kImpulse: return &f.impulse_kNs_per_m;
  }
  return nullptr;
}

std::string Opt(const std::optional<double>& v) { return data::CsvNumber(v); }
// A CSV cell: the number, or empty when there is none.
std::string Cell(double v) { return std::isfinite(v) ? data::CsvNumber(v) : std::string(); }

void PrintPlan(const std::vector<StudyCase>& cases, const std::vector<StudyRun>& runs,
               const ResolutionStudyConfig& cfg, std::ostream& out) {
  out << "plan of the resolution study: " << runs.size() << " run(s), preset paper"
      << (cfg.quick_rows ? " (and quick: case/q rows)" : "") << ", 1 thread "
      << "each, --jobs " << cfg.jobs << " (nothing is run)\n";
  for (const StudyCase& c : cases)
    out << "  " << c.name << " (" << c.row_label << "): h0 " << c.inputs.h0_m << " m, alpha0 "
        << c.inputs.alpha0_deg << " deg, u0 " << c.inputs.u0_m_per_s << " m/s, n0 " << c.inputs.n0
        << ", L " << c.inputs.L_m << " m\n";
  out << Printf("%-5s %6s %6s %6s %4s %10s %10s %9s %10s %12s %10s\n", "case", "D/h0", "D_m",
                "safety", "seed", "particles", "dt_s", "t_limit_s", "steps_ub", "part_steps_ub",
                "cpu_s_exp");
  double ps = 0;
  for (const StudyRun& r : runs) {
    const double cpu = r.cost.particle_steps * cfg.ns_per_particle_step * 1e-9 * cfg.steps_ratio;
    ps += r.cost.particle_steps;
    out << Printf("%-5s %6s %6.4g %6s %4llu %10.0f %10.3e %9.3f %10.0f %12.4e %10.0f\n",
                  (cases[r.case_index].name + (r.preset == "paper" ? "" : "/q")).c_str(),
                  SettingLabel(r.d_over_h0).c_str(), r.D_m,
                  SettingLabel(r.safety).c_str(), static_cast<unsigned long long>(r.seed),
                  r.cost.particles, r.cost.dt_s, r.plan.rules.end_time_s, r.cost.steps,
                  r.cost.particle_steps, cpu);
  }
  const double cpu_ub = ps * cfg.ns_per_particle_step * 1e-9;
  const double cpu_exp = cpu_ub * cfg.steps_ratio;
  out << Printf("total: %zu run(s), %.4e particle-steps (upper bound: every run to its time limit)\n",
                runs.size(), ps);
  out << "cpu time, upper bound: " << Printf("%.4e", ps) << " particle-steps x "
      << cfg.ns_per_particle_step << " ns = " << Duration(cpu_ub) << '\n';
  out << "cpu time, expected: x " << cfg.steps_ratio
      << " (steps ratio: runs stop at rest) = " << Duration(cpu_exp) << "; wall with --jobs "
      << cfg.jobs << " about " << Duration(cpu_exp / std::max(1, cfg.jobs))
      << " on as many free cores (the largest run bounds it from below)\n";
}

}  // namespace

Violations ResolutionStudyConfig::Validate() const {
  Violations v;
  if (cases.empty()) v.Add("--cases: empty; must name some of " + std::string(kKnownCases));
  for (const std::string& c : cases)
    if (c != "T01" && c != "high" && c != "low")
      v.Add("--cases = '" + c + "'; must be one of " + kKnownCases);
  for (std::size_t i = 0; i < cases.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (cases[i] == cases[j]) v.Add("--cases: '" + cases[i] + "' named twice");
  if (d_over_h0.empty()) v.Add("--d-over-h0: empty; must list at least one value");
  for (double x : d_over_h0)
    if (!(std::isfinite(x) && x > 0 && x < 1))
      v.Add("--d-over-h0 = " + FormatNumber(x) + "; must be in (0, 1)");
  for (double x : extra_safety)
    if (!(std::isfinite(x) && x > 0 && x <= pipeline::kMaxTimeStepSafety))
      v.Add("--safety = " + FormatNumber(x) + "; must be in (0, " +
                  FormatNumber(pipeline::kMaxTimeStepSafety) + "]");
  if (!(std::isfinite(safety_d_over_h0) && safety_d_over_h0 > 0 && safety_d_over_h0 < 1))
    v.Add("--safety-at = " + FormatNumber(safety_d_over_h0) + "; must be in (0, 1)");
  if (seeds.empty()) v.Add("--seeds: empty; must list at least one seed");
  for (std::size_t i = 0; i < seeds.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (seeds[i] == seeds[j]) v.Add("--seeds: " + std::to_string(seeds[i]) + " named twice");
  if (jobs < 1) v.Add("--jobs = " + std::to_string(jobs) + "; must be >= 1");
  if (t_end_s && !(std::isfinite(*t_end_s) && *t_end_s > 0))
    v.Add("--t-end = " + FormatNumber(*t_end_s) + "; must be a finite number > 0 (s)");
  if (!(std::isfinite(ns_per_particle_step) && ns_per_particle_step > 0))
    v.Add("ns_per_particle_step = " + FormatNumber(ns_per_particle_step) + "; must be > 0");
  if (!(std::isfinite(steps_ratio) && steps_ratio > 0 && steps_ratio <= 1))
    v.Add("steps_ratio = " + FormatNumber(steps_ratio) + "; must be in (0, 1]");
  return v;
}

int RunResolutionStudy(const ResolutionStudyConfig& cfg, std::ostream& out, std::ostream& err) {
  Violations v;
  v.Append(cfg.Validate());
  v.ThrowIfAny();
  const impact::Preset* paper = impact::FindPreset("paper");
  if (paper == nullptr) throw std::runtime_error("the paper preset is missing");
  const double default_safety = paper->time_step_safety;
  const fs::path campaign = cfg.campaign_path.empty() ? data::DefaultCampaignPath() : cfg.campaign_path;
  const std::vector<StudyCase> cases = ResolveCases(cfg.cases, campaign);

  // The grid: every D/h0 at the default safety, the extra safeties at one D/h0.
  std::vector<std::pair<double, double>> settings;  // (D/h0, safety)
  auto add = [&settings](double dh, double s) {
    for (const auto& [a, b] : settings)
      if (SameSetting(a, dh) && SameSetting(b, s)) return;
    settings.emplace_back(dh, s);
  };
  std::vector<double> grid_dh;
  for (double x : cfg.d_over_h0) {
    grid_dh.push_back(SnapToFraction(x));
    add(grid_dh.back(), default_safety);
  }
  for (double s : cfg.extra_safety) add(SnapToFraction(cfg.safety_d_over_h0), s);

  std::vector<StudyRun> runs;
  const fs::path run_dir = cfg.output_dir / "runs";
  // Plans run r (case, preset, seed and name set; for paper also D/h0, D and
  // safety) with the study's common settings; a quick run takes its D and
  // safety from its plan. Planning errors are collected, not thrown.
  auto add_run = [&](StudyRun r, pipeline::SimulationRequest q) {
    const StudyCase& c = cases[r.case_index];
    r.file = run_dir / (r.name + ".h5");
    q.id = r.name;
    q.preset = r.preset;
    q.t_end_s = cfg.t_end_s;
    q.seed = r.seed;
    q.threads = 1;
    try {
      r.plan = pipeline::PlanSimulation(q);
      r.cost = pipeline::EstimateCost(r.plan);
      if (r.preset != "paper") {
        r.D_m = r.plan.scene.D_m;
        r.d_over_h0 = r.D_m / c.inputs.h0_m;
        r.safety = r.plan.settings.engine.time_step_safety;
      }
    } catch (const InputError& e) {
      std::stringstream lines(e.what());
      for (std::string line; std::getline(lines, line);) v.Add(Describe(c, r) + ": " + line);
    }
    runs.push_back(std::move(r));
  };
  for (std::size_t ci = 0; ci < cases.size(); ++ci) {
    for (const auto& [dh, safety] : settings) {
      for (std::uint64_t seed : cfg.seeds) {
        StudyRun r;
        r.case_index = ci;
        r.d_over_h0 = dh;
        r.safety = safety;
        r.seed = seed;
        r.name = cases[ci].name + "_Dh" + SettingLabel(dh) + "_s" + SettingLabel(safety) + "_seed" +
                 std::to_string(seed);
        pipeline::SimulationRequest q;
        pipeline::SetCase(cases[ci].inputs, &q);
        // Rounded to 1 nm so that 1/15 x 3 m is the paper preset's 0.2 m exactly.
        r.D_m = std::round(dh * cases[ci].inputs.h0_m * 1e9) / 1e9;
        q.D_m = r.D_m;
        if (!SameSetting(safety, default_safety)) q.time_step_safety = safety;
        add_run(std::move(r), q);
      }
    }
    if (!cfg.quick_rows) continue;
    for (std::uint64_t seed : cfg.seeds) {
      StudyRun r;
      r.case_index = ci;
      r.preset = "quick";
      r.seed = seed;
      r.name = cases[ci].name + "_quick_seed" + std::to_string(seed);
      pipeline::SimulationRequest q;
      pipeline::SetCase(cases[ci].inputs, &q);
      add_run(std::move(r), q);
    }
  }
  v.ThrowIfAny();

  if (cfg.plan_only) {
    std::vector<StudyRun> ordered = runs;
    std::stable_sort(ordered.begin(), ordered.end(), [](const StudyRun& a, const StudyRun& b) {
      return a.cost.particle_steps > b.cost.particle_steps;
    });
    PrintPlan(cases, ordered, cfg, out);
    return 0;
  }

  fs::create_directories(run_dir);
  const std::size_t total = runs.size();
  std::size_t finished = 0;
  std::vector<bool> pending(total, true);
  for (std::size_t i = 0; i < total; ++i) {
    StudyRun& r = runs[i];
    std::string why;
    if (!data::IsCompleteDataset(r.file, &why)) continue;
    std::string mismatch;
    try {
      mismatch = SettingsMismatch(data::ReadDataset(r.file), r.plan);
    } catch (const std::exception& e) {
      mismatch = e.what();
    }
    if (!mismatch.empty()) {
      err << "rerun " << r.file.string() << ": it holds another run (" << mismatch << ")\n";
      continue;
    }
    pending[i] = false;
    r.status = "resumed";
    ++finished;
    err << "resumed " << Describe(cases[r.case_index], r) << ": " << r.file.string()
        << " is complete, not re-run (" << finished << "/" << total << " runs)\n";
  }

  std::vector<pipeline::TaskQueue::Task> tasks(total);
  for (std::size_t i = 0; i < total; ++i) tasks[i].cost = runs[i].cost.particle_steps;
  pipeline::TaskQueue queue(tasks, pending);
  std::mutex mutex;
  int failures = 0;
  auto worker = [&]() {
    for (;;) {
      std::size_t i = 0;
      {
        std::lock_guard<std::mutex> lock(mutex);
        const pipeline::TaskQueue::Next next = queue.Take();
        if (next.kind != pipeline::TaskQueue::Kind::kRun) return;  // no prerequisites: never kWait
        i = next.task;
        err << "start " << Describe(cases[runs[i].case_index], runs[i]) << ": about "
            << Printf("%.0f", runs[i].cost.particles) << " particles, time limit "
            << runs[i].plan.rules.end_time_s << " s\n"
            << std::flush;
      }
      StudyRun& r = runs[i];
      std::string line, status = "done";
      bool ok = true;
      try {
        const pipeline::SimulationOutput o = pipeline::RunSimulation(r.plan, {});
        data::WriteDataset(r.file, o.dataset);
        const pipeline::SimulationSummary& s = o.summary;
        line = Printf("%zu particles, %lld steps, wall %.1f s, %.1f ns/particle-step, %s",
                      s.particles, static_cast<long long>(s.steps), s.wall_s,
                      s.ns_per_particle_step, std::string(dem::ToString(s.stop_reason)).c_str());
      } catch (const std::exception& e) {
        ok = false;
        status = std::string("failed: ") + e.what();
        line = status;
      }
      std::lock_guard<std::mutex> lock(mutex);
      r.status = status;
      queue.Finish(i, ok);
      if (!ok) ++failures;
      ++finished;
      err << (ok ? "done " : "error: ") << Describe(cases[r.case_index], r) << ": " << line << " ("
          << finished << "/" << total << " runs)\n"
          << std::flush;
    }
  };
  const std::size_t n_workers = std::min<std::size_t>(static_cast<std::size_t>(cfg.jobs), queue.pending());
  std::vector<std::thread> team;
  for (std::size_t t = 0; t < n_workers; ++t) team.emplace_back(worker);
  for (auto& t : team) t.join();

  // Read every run back (resumed or new) and extract its quantities.
  pipeline::ExtractionSettings extraction;
  extraction.default_u_m_m_per_s =
      data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set.material.u_m_m_per_s;
  extraction.default_u_m_source = "published coefficients";
  std::vector<ReadBack> measured(total);
  std::vector<double> t_common(cases.size(), std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < total; ++i) {
    if (runs[i].status.rfind("failed", 0) == 0) continue;
    measured[i] = ReadRun(runs[i], extraction);
    if (measured[i].ok && !measured[i].blew_up && !measured[i].t_s.empty())
      t_common[runs[i].case_index] = std::min(t_common[runs[i].case_index], measured[i].t_s.back());
  }
  std::vector<RunRecord> records;
  std::vector<std::size_t> record_run;
  // Per run and quantity: the extraction's quality and note, for runs.csv.
  std::vector<std::array<std::string, kQuantityCount>> quality_notes(total);
  for (std::size_t i = 0; i < total; ++i) {
    const StudyRun& r = runs[i];
    ReadBack& m = measured[i];
    if (!m.ok) {
      if (!m.problem.empty()) {
        err << "error: " << r.file.string() << ": " << m.problem << '\n';
        ++failures;
      }
      continue;
    }
    RunRecord rec;
    rec.case_name = cases[r.case_index].name;
    rec.preset = r.preset;
    rec.d_over_h0 = r.d_over_h0;
    rec.D_m = r.D_m;
    rec.time_step_safety = r.safety;
    rec.seed = r.seed;
    rec.particles = m.particles;
    rec.steps = m.steps;
    rec.wall_s = m.wall_s;
    rec.ns_per_particle_step = m.ns_per_particle_step;
    for (std::size_t k = 0; k < kQuantityCount; ++k) {
      const Quantity q = QuantityAt(k);
      if (!m.have_features) {
        rec.notes[k] = "not extracted: " + m.features_problem;
        continue;
      }
      if (q == Quantity::kImpulse) {
        const double tc = t_common[r.case_index];
        if (m.f_kN_per_m.size() == m.t_s.size() && m.t_s.size() >= 2 && std::isfinite(tc)) {
          rec.values[k] = ImpulseTo(m.t_s, m.f_kN_per_m, tc);
          m.impulse_window_s = tc - m.t_s.front();
        } else {
          rec.notes[k] = "no force record to integrate";
        }
        continue;
      }
      const fit::Measured& f = *FeatureOf(m.features, q);
      if (f.usable() && std::isfinite(f.value)) rec.values[k] = f.value;
      else rec.notes[k] = "not identifiable: " + f.note;
      rec.doubtful[k] = f.quality == fit::Quality::kDoubtful;
      quality_notes[i][k] = std::string(fit::ToString(f.quality)) + (f.note.empty() ? "" : ": " + f.note);
    }
    records.push_back(std::move(rec));
    record_run.push_back(i);
  }

  StudyGrid grid;
  grid.cases = cfg.cases;
  grid.d_over_h0 = grid_dh;
  grid.default_safety = default_safety;
  const std::vector<CaseTable> tables = BuildTables(records, grid);
  for (std::size_t ci = 0; ci < tables.size(); ++ci) {
    const StudyCase& c = cases[ci];
    out << "## " << c.name << " (" << c.row_label << "): h0 " << c.inputs.h0_m << " m, alpha0 "
        << c.inputs.alpha0_deg << " deg, u0 " << c.inputs.u0_m_per_s << " m/s, n0 " << c.inputs.n0
        << ", L " << c.inputs.L_m << " m; preset paper\n\n";
    out << FormatMarkdown(tables[ci]);
    if (std::isfinite(t_common[ci]))
      out << "impulse over the common window [0, " << Printf("%.4g", t_common[ci])
          << "] s (the shortest record of the case)\n";
    out << '\n';
  }

  // resolution.csv: one row per case x D/h0 x safety.
  std::string csv = "case,campaign_row,preset,d_over_h0,D_m,time_step_safety,is_reference,seeds,particles,"
                    "steps,wall_s,ns_per_particle_step";
  for (std::size_t k = 0; k < kQuantityCount; ++k) {
    const QuantityInfo& in = Info(QuantityAt(k));
    const std::string base = std::string(in.label) + "_";
    csv += "," + base + "mean_" + in.csv_suffix + "," + base + "sd_" + in.csv_suffix + "," + base +
           "n," + base + "error_percent," + base + "sd_percent," + base + "combined_se_" +
           in.csv_suffix + "," + base + "verdict," + base + "note";
  }
  csv += ",reference_d_over_h0,reference_time_step_safety,impulse_window_s,problem\n";
  for (std::size_t ci = 0; ci < tables.size(); ++ci) {
    const CaseTable& t = tables[ci];
    for (const TableRow& row : t.rows) {
      csv += data::CsvText(t.case_name) + "," + data::CsvText(cases[ci].row_label) + "," +
             data::CsvText(row.preset) + "," + data::CsvNumber(row.d_over_h0) + "," + data::CsvNumber(row.D_m) + "," +
             data::CsvNumber(row.time_step_safety) + "," + (row.is_reference ? "1" : "0") + "," +
             std::to_string(row.seeds) + "," + Cell(row.particles) + "," + Cell(row.steps) + "," +
             Cell(row.wall_s) + "," + Cell(row.ns_per_particle_step);
      for (const QuantityStats& s : row.q) {
        auto pct = [](const std::optional<double>& x) {
          return x ? std::optional<double>(100.0 * *x) : std::nullopt;
        };
        csv += "," + Opt(s.mean) + "," + Opt(s.sd) + "," + std::to_string(s.n) + "," +
               Opt(pct(s.error_rel)) + "," + Opt(pct(s.sd_rel)) + "," + Opt(s.combined_se) + "," +
               data::CsvText(ToString(s.verdict)) + "," + data::CsvText(s.note);
      }
      csv += "," + data::CsvNumber(t.reference_d_over_h0) + "," +
             data::CsvNumber(t.reference_safety) + "," +
             (std::isfinite(t_common[ci]) ? data::CsvNumber(t_common[ci]) : std::string()) + "," +
             data::CsvText(t.problem) + "\n";
    }
  }
  data::WriteTextFileAtomic(cfg.output_dir / "resolution.csv", csv);

  // runs.csv: one row per run.
  std::string rc = "case,campaign_row,preset,d_over_h0,D_m,time_step_safety,seed,file,status,stop_reason,"
                   "particles,steps,dt_s,wall_s,ns_per_particle_step,record_end_s,"
                   "f_max_raw_kN_per_m,t_max_raw_s";
  for (std::size_t k = 0; k < kQuantityCount; ++k) {
    const QuantityInfo& in = Info(QuantityAt(k));
    rc += "," + std::string(in.label) + "_" + in.csv_suffix + "," + in.label + "_note";
  }
  rc += ",impulse_window_s,impulse_whole_record_kNs_per_m,f_p_std_error_kN_per_m,"
        "t_p_std_error_s,T_std_error_s,f_res_std_error_kN_per_m,h_res_std_error_m\n";
  std::size_t next_record = 0;
  for (std::size_t i = 0; i < total; ++i) {
    const StudyRun& r = runs[i];
    const ReadBack& m = measured[i];
    const RunRecord* rec = next_record < record_run.size() && record_run[next_record] == i
                               ? &records[next_record++]
                               : nullptr;
    std::string status = r.status.empty() ? std::string("not run") : r.status;
    if (!m.ok && !m.problem.empty()) status += "; unreadable: " + m.problem;
    rc += data::CsvText(cases[r.case_index].name) + "," + data::CsvText(cases[r.case_index].row_label) +
          "," + data::CsvText(r.preset) + "," + data::CsvNumber(r.d_over_h0) + "," + data::CsvNumber(r.D_m) + "," +
          data::CsvNumber(r.safety) + "," + std::to_string(r.seed) + "," +
          data::CsvText(r.file.lexically_relative(cfg.output_dir).string()) + "," + data::CsvText(status) +
          "," + data::CsvText(m.stop_reason) + "," + Cell(m.particles) + "," + Cell(m.steps) + "," +
          Cell(m.dt_s) + "," + Cell(m.wall_s) + "," + Cell(m.ns_per_particle_step) + "," +
          (m.t_s.empty() ? std::string() : data::CsvNumber(m.t_s.back())) + "," + Cell(m.f_max_raw) +
          "," + Cell(m.t_max_raw);
    for (std::size_t k = 0; k < kQuantityCount; ++k) {
      std::string note = rec ? rec->notes[k] : std::string();
      if (note.empty()) note = quality_notes[i][k];
      rc += "," + (rec ? Opt(rec->values[k]) : std::string()) + "," + data::CsvText(note);
    }
    rc += "," + Cell(m.impulse_window_s) + "," +
          (m.have_features && m.features.impulse_kNs_per_m.usable()
               ? Cell(m.features.impulse_kNs_per_m.value)
               : std::string());
    for (Quantity q : {Quantity::kFMax, Quantity::kTp, Quantity::kPeriod, Quantity::kFRes,
                       Quantity::kHRes})
      rc += "," + (m.have_features ? Cell(FeatureOf(m.features, q)->std_error) : std::string());
    rc += "\n";
  }
  data::WriteTextFileAtomic(cfg.output_dir / "runs.csv", rc);
  err << "wrote " << (cfg.output_dir / "resolution.csv").string() << " and "
      << (cfg.output_dir / "runs.csv").string() << '\n';
  for (const CaseTable& t : tables)
    if (!t.problem.empty()) err << "warning: " << t.problem << '\n';
  if (failures > 0) {
    err << "error: " << failures << " run(s) failed (listed above); the tables hold the others\n";
    return 1;
  }
  return 0;
}

}  // namespace impactfit::bench
