#include "impactfit/pipeline/adaptive.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "impactfit/core/duration.h"
#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/campaign_file.h"
#include "impactfit/fit/loading_function.h"
#include "impactfit/fit/validation.h"
#include "impactfit/fit/validity.h"
#include "impactfit/pipeline/campaign_plan.h"

namespace impactfit::pipeline {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr std::size_t N = fit::kNumCoefficients;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// The candidates with their planned CPU seconds at the campaign's settings.
std::vector<fit::DesignCandidate> CostedCandidates(const std::vector<fit::ImpactCase>& cases,
                                                   const RunOptions& run, int* unplanned) {
  std::vector<fit::DesignCandidate> out;
  for (const fit::ImpactCase& c : cases) {
    if (const auto cpu = ExpectedCpuSeconds(c, run)) out.push_back({"", c, *cpu});
    else ++*unplanned;
  }
  return out;
}

bool SameInputs(const fit::ImpactCase& a, const data::CampaignCase& b) {
  const auto eq = [](double x, double y) { return std::abs(x - y) <= 1e-9 * std::max(1.0, std::abs(x)); };
  return eq(a.h0_m, b.h0_m) && eq(a.alpha0_deg, b.alpha0_deg) && eq(a.u0_m_per_s, b.u0_m_per_s) &&
         eq(a.n0, b.n0) && eq(a.L_m.value_or(0.0), b.L_m);
}

data::CampaignCase Row(const std::string& id, const std::string& group, const fit::ImpactCase& c) {
  data::CampaignCase r;
  r.id = id;
  r.group = group;
  r.h0_m = c.h0_m;
  r.alpha0_deg = c.alpha0_deg;
  r.L_m = c.L_m.value_or(0.0);
  r.n0 = c.n0;
  r.u0_m_per_s = c.u0_m_per_s;
  return r;
}


struct HeldOut {
  double nrmse = kNaN, f_max = kNaN, impulse = kNaN, f_res = kNaN;
  int cases = 0;
};

// The reference: its cases inside the validity domain and their records,
// and the widths of its staged fit.
struct Reference {
  std::vector<fit::CaseFeatures> cases;
  std::vector<fit::CaseRecord> records;
  std::array<double, N> widths{};
  bool present = false;
};

HeldOut ScoreHeldOut(const Reference& ref, const fit::CoefficientSet& set) {
  HeldOut h{0, 0, 0, 0, 0};
  int with_res = 0;
  for (std::size_t i = 0; i < ref.cases.size(); ++i) {
    const fit::CaseFeatures& c = ref.cases[i];
    try {
      const fit::LoadingFunction lf(c.impact, set, set.contact_height_shape);
      const auto& fr = c.f_res_kN_per_m;
      const fit::CurveComparison cmp = fit::CompareWithRecord(
          lf, ref.records[i].t_s, ref.records[i].f_kN_per_m,
          fr.usable() && c.at_rest ? std::optional<double>(fr.value) : std::nullopt);
      h.nrmse += cmp.nrmse;
      h.f_max += std::abs(cmp.peak_error);
      h.impulse += std::abs(cmp.impulse_error);
      if (cmp.residual_error) {
        h.f_res += std::abs(*cmp.residual_error);
        ++with_res;
      }
      ++h.cases;
    } catch (const InputError&) {
      // the loading function is undefined for this case with these coefficients
    }
  }
  if (h.cases == 0) return HeldOut{};
  h.nrmse /= h.cases;
  h.f_max /= h.cases;
  h.impulse /= h.cases;
  h.f_res = with_res ? h.f_res / with_res : kNaN;
  return h;
}

struct RoundRow {
  int round = 0;
  int cases = 0;
  double cpu_s = 0, wall_s = 0;
  std::array<double, N> widths{};
  HeldOut held;
};

// What the final analysis is given: reserve_fraction of the budget, and at
// least min_reserve_s, or 30 % of a budget too short for that.
double Reserve(const AdaptiveConfig& cfg) {
  return std::max(cfg.reserve_fraction * cfg.budget_wall_s,
                  std::min(cfg.min_reserve_s, 0.3 * cfg.budget_wall_s));
}

std::string Cell(double x) { return std::isfinite(x) ? Printf("%.6g", x) : ""; }

std::string RoundsCsv(const std::vector<RoundRow>& rows, const Reference& ref) {
  std::ostringstream s;
  s << "round,cases,cpu_s,wall_s";
  for (const auto& info : fit::CoefficientTable()) s << ",width_" << info.name;
  if (ref.present) {
    for (const auto& info : fit::CoefficientTable()) s << ",ratio_" << info.name;
    s << ",held_out_cases,held_out_nrmse,held_out_f_max,held_out_impulse,held_out_f_res";
  }
  s << '\n';
  for (const RoundRow& r : rows) {
    s << r.round << ',' << r.cases << ',' << Printf("%.1f", r.cpu_s) << ',' << Printf("%.1f", r.wall_s);
    for (double w : r.widths) s << ',' << Cell(w);
    if (ref.present) {
      for (std::size_t j = 0; j < N; ++j) s << ',' << Cell(r.widths[j] / ref.widths[j]);
      s << ',' << r.held.cases << ',' << Cell(r.held.nrmse) << ',' << Cell(r.held.f_max) << ','
        << Cell(r.held.impulse) << ',' << Cell(r.held.f_res);
    }
    s << '\n';
  }
  return s.str();
}

// The widest interval against the reference's (infinite where the round
// does not identify a coefficient the reference does).
std::pair<double, std::string> Worst(const RoundRow& r, const Reference& ref) {
  double worst = 0;
  std::string name = "-";
  for (std::size_t j = 0; j < N; ++j) {
    if (!std::isfinite(ref.widths[j])) continue;
    const double q = std::isfinite(r.widths[j]) ? r.widths[j] / ref.widths[j]
                                                : std::numeric_limits<double>::infinity();
    if (q > worst) {
      worst = q;
      name = std::string(fit::CoefficientTable()[j].name);
    }
  }
  return {worst, name};
}

std::string AdaptiveMarkdown(const AdaptiveConfig& cfg, const std::vector<RoundRow>& rows,
                             const Reference& ref, double total_wall_s,
                             const std::vector<std::string>& notes) {
  std::ostringstream s;
  s << "# Adaptive recalibration: rounds\n\n";
  s << Printf("Budget %s of wall time on %u cores (%s held back for the final analysis); "
              "took %s.\n\n",
              FormatDuration(cfg.budget_wall_s).c_str(), cfg.cores,
              FormatDuration(Reserve(cfg)).c_str(),
              FormatDuration(total_wall_s).c_str());
  for (const std::string& n : notes) s << "- " << n << "\n";
  s << "\n| round | cases | CPU of the runs | wall | widest 95 % interval";
  if (ref.present) s << " / reference | held-out NRMSE | f_max | impulse | f_res";
  s << " |\n|---|---|---|---|---";
  if (ref.present) s << "|---|---|---|---";
  s << "|\n";
  for (const RoundRow& r : rows) {
    s << "| " << (r.round == 0 ? std::string("seed") : std::to_string(r.round)) << " | " << r.cases
      << " | " << FormatDuration(r.cpu_s) << " | " << FormatDuration(r.wall_s) << " | ";
    if (ref.present) {
      const auto [w, name] = Worst(r, ref);
      s << (std::isfinite(w) ? Printf("%.2f (%s)", w, name.c_str()) : name + " not identifiable");
      s << Printf(" | %.3f | %.1f %% | %.1f %% | %.1f %%", r.held.nrmse, 100 * r.held.f_max,
                  100 * r.held.impulse, 100 * r.held.f_res);
    } else {
      int identified = 0;
      for (double w : r.widths) identified += std::isfinite(w);
      s << identified << " of 18 coefficients identified";
    }
    s << " |\n";
  }
  if (ref.present && !rows.empty()) {
    s << "\nLast round's 95 % interval widths against the reference fit (" << ref.cases.size()
      << " cases of " << cfg.reference_records.string() << ", staged fit):\n\n"
      << "| coefficient | width | reference | ratio |\n|---|---|---|---|\n";
    const RoundRow& last = rows.back();
    for (std::size_t j = 0; j < N; ++j)
      s << "| " << fit::CoefficientTable()[j].name << " | " << Cell(last.widths[j]) << " | "
        << Cell(ref.widths[j]) << " | " << Cell(last.widths[j] / ref.widths[j]) << " |\n";
  }
  s << "\nEach round: `rounds/<k>/` (features.csv, coefficients.json of the staged fit); "
       "`campaign.csv` lists every case run (group seed or round<k>); the final analysis of all "
       "of them is `report.md`.\n";
  return s.str();
}

}  // namespace

Violations AdaptiveConfig::Validate() const {
  Violations v;
  if (!(budget_wall_s > 0 && std::isfinite(budget_wall_s)))
    v.Add("--budget = " + std::to_string(budget_wall_s) + " s; must be > 0");
  if (seed_cases < 3 || seed_cases > 1000)
    v.Add("--seed-cases = " + std::to_string(seed_cases) + "; must be in [3, 1000]");
  if (batch < 0 || batch > 1000) v.Add("--batch = " + std::to_string(batch) + "; must be in [0, 1000]");
  if (pool < seed_cases || pool > 100000)
    v.Add("--pool = " + std::to_string(pool) + "; must be in [--seed-cases, 100000]");
  v.Append(domain.Validate(), "--");
  return v;
}

int RunAdaptiveRecalibration(const AdaptiveConfig& cfg, RecalibrationContext ctx,
                             RecalibrationReport* report, std::ostream& log) {
  cfg.Validate().ThrowIfAny();
  const auto t_start = Clock::now();
  const fs::path dir = ctx.dir;
  const fs::path campaign_path = dir / "campaign.csv";
  const fs::path runs = dir / "runs";
  const double reserve = Reserve(cfg);
  const int batch = cfg.batch > 0 ? cfg.batch : 2 * static_cast<int>(std::max(1u, cfg.cores));
  std::vector<std::string> notes;

  // 1. Candidates and seed (or the design so far, on resume).
  int unplanned = 0;
  const std::vector<fit::ImpactCase> pool_cases =
      fit::SpaceFillingCases(cfg.domain, cfg.pool, cfg.pool_seed, ctx.published.domain);
  std::vector<fit::DesignCandidate> pool = CostedCandidates(pool_cases, cfg.campaign.run, &unplanned);
  if (pool.size() < static_cast<std::size_t>(cfg.seed_cases))
    throw InputError(Printf("the candidate domain gives %zu plannable cases (%d refused by the "
                            "planner); the seed needs %d",
                            pool.size(), unplanned, cfg.seed_cases));
  notes.push_back(Printf("%zu candidate cases (space-filling in the envelope, n0 in steps of %g; "
                         "%d the planner refused)",
                         pool.size(), cfg.domain.n0_step, unplanned));
  std::vector<data::CampaignCase> design;
  std::vector<bool> taken(pool.size(), false);
  int next_round = 0;
  if (cfg.campaign.resume && fs::exists(campaign_path)) {
    design = data::ReadCampaign(campaign_path);
    for (const auto& row : design) {
      for (std::size_t i = 0; i < pool.size(); ++i)
        if (SameInputs(pool[i].impact, row)) taken[i] = true;
      if (row.group.rfind("round", 0) == 0)
        next_round = std::max(next_round, std::atoi(row.group.c_str() + 5));
    }
    ++next_round;
    log << Printf("resuming the design of %s: %zu cases, next round %d\n",
                  campaign_path.string().c_str(), design.size(), next_round);
  } else {
    const std::vector<std::size_t> seed =
        fit::CheapSpaceFillingSeed(pool, static_cast<std::size_t>(cfg.seed_cases));
    double cpu = 0;
    for (std::size_t k = 0; k < seed.size(); ++k) {
      taken[seed[k]] = true;
      cpu += pool[seed[k]].cpu_s;
      design.push_back(Row(Printf("S%02zu", k + 1), "seed", pool[seed[k]].impact));
    }
    log << Printf("seed: %zu cases, planned CPU %s\n", seed.size(), FormatDuration(cpu).c_str());
  }

  // The reference records: their staged fit and their curves, once.
  Reference ref;
  if (!cfg.reference_records.empty()) {
    RecalibrationContext rc = ctx;
    rc.dir = dir / "reference";
    rc.options.bootstrap_resamples = 0;
    fs::create_directories(rc.dir);
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(cfg.reference_records))
      if (e.is_regular_file() && e.path().extension() == ".h5") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    RecalibrationReport rr;
    rr.records_dir = cfg.reference_records.string();
    log << "reference: " << files.size() << " records of " << cfg.reference_records.string() << "\n";
    std::ostringstream quiet;
    const std::vector<fit::CaseFeatures> cases = ExtractFeatures(rc, &files, &rr, quiet);
    const FitOutcome fo = FitRecalibration(rc, cases, files, &rr, quiet);
    ref.widths = fit::IntervalWidths(rr.fit);
    for (std::size_t i = 0; i < cases.size(); ++i) {
      if (fit::CheckValidity(cases[i].impact, ctx.published.domain).AnyFail()) continue;
      ref.cases.push_back(cases[i]);
      ref.records.push_back(fo.curves.records[i]);
    }
    ref.present = true;
    notes.push_back(Printf("reference: the staged fit of %zu records of %s; held out: its %zu cases "
                           "inside the validity domain (none is run by the design)",
                           cases.size(), cfg.reference_records.string().c_str(), ref.cases.size()));
  }

  // 2-3. Rounds.
  std::vector<RoundRow> rows;
  int status = 0;
  double last_analysis_s = 0;
  for (int round = next_round;; ++round) {
    data::WriteCampaign(campaign_path, design,
                        {"impactfit recalibrate --adaptive: every case chosen so far (group seed or "
                         "round<k>)"});
    CampaignConfig camp = cfg.campaign;
    camp.file = campaign_path.string();
    camp.output = runs.string();
    camp.cases.clear();
    camp.resume = true;  // the earlier rounds' runs are reused
    camp.log = &log;
    log << Printf("\n-- round %d: %zu cases (%s elapsed) --\n", round, design.size(),
                  FormatDuration(Seconds(t_start)).c_str())
        << std::flush;
    status = std::max(status, RunCampaign(camp));
    const auto t_analysis = Clock::now();
    RecalibrationContext rc = ctx;
    rc.dir = dir / "rounds" / std::to_string(round);
    rc.campaign_path = campaign_path;
    rc.runs = runs;
    rc.options.bootstrap_resamples = 0;
    fs::create_directories(rc.dir);
    RecalibrationReport rr;
    std::vector<fs::path> files = CompleteRuns(campaign_path, "", runs, &rr);
    std::ostringstream quiet;
    const std::vector<fit::CaseFeatures> cases = ExtractFeatures(rc, &files, &rr, quiet);
    const FitOutcome fo = FitRecalibration(rc, cases, files, &rr, quiet);
    AddRecordedRunCosts(files, &rr);
    RoundRow row;
    row.round = round;
    row.cases = static_cast<int>(cases.size());
    row.cpu_s = rr.runs_recorded_wall_s;
    row.widths = fit::IntervalWidths(rr.fit);
    fit::CoefficientSet set = fo.refit;
    if (ref.present) row.held = ScoreHeldOut(ref, set);
    last_analysis_s = Seconds(t_analysis);
    row.wall_s = Seconds(t_start);
    rows.push_back(row);
    int identified = 0;
    for (double w : row.widths) identified += std::isfinite(w);
    log << Printf("round %d: %d cases, runs' CPU %s, %d of 18 coefficients identified", round,
                  row.cases, FormatDuration(row.cpu_s).c_str(), identified);
    if (ref.present) {
      const auto [w, name] = Worst(row, ref);
      log << Printf("; widest interval %.2f x the reference's (%s); held-out NRMSE %.3f", w,
                    name.c_str(), row.held.nrmse);
    }
    log << "\n" << std::flush;
    data::WriteTextFileAtomic(dir / "rounds.csv", RoundsCsv(rows, ref));

    // The next batch within what is left.
    const double left_wall = cfg.budget_wall_s - Seconds(t_start) - reserve - last_analysis_s;
    const double cpu_budget = left_wall * std::max(1u, cfg.cores);
    if (cpu_budget <= 0) {
      log << "budget spent\n";
      break;
    }
    std::vector<fit::DesignCandidate> cand;
    std::vector<std::size_t> index;
    for (std::size_t i = 0; i < pool.size(); ++i)
      if (!taken[i]) {
        cand.push_back(pool[i]);
        index.push_back(i);
      }
    if (cand.empty()) break;
    fit::DesignOptions o;
    o.count = batch;
    o.budget_cpu_s = cpu_budget;
    set.domain = ctx.published.domain;  // candidates are judged by the fits' own domain
    const fit::DesignResult d = fit::ProposeDesign(set, cases, cand, o);
    if (d.picks.empty()) {
      log << Printf("no candidate fits in the %s CPU left\n", FormatDuration(cpu_budget).c_str());
      break;
    }
    for (std::size_t k = 0; k < d.picks.size(); ++k) {
      const std::size_t i = index[d.picks[k].candidate];
      taken[i] = true;
      design.push_back(Row(Printf("R%d_%02zu", round + 1, k + 1), "round" + std::to_string(round + 1),
                           pool[i].impact));
    }
    log << Printf("next: %zu cases, planned CPU %s (log det gain %.3g)\n", d.picks.size(),
                  FormatDuration(d.cpu_s).c_str(), d.log_det_gain);
  }

  // 4. The final analysis of every run into DIR.
  log << Printf("\n-- final analysis of %zu cases (%s elapsed) --\n", design.size(),
                FormatDuration(Seconds(t_start)).c_str())
      << std::flush;
  ctx.campaign_path = campaign_path;
  ctx.runs = runs;
  std::vector<fs::path> files = CompleteRuns(campaign_path, "", runs, report);
  const std::vector<fit::CaseFeatures> cases = ExtractFeatures(ctx, &files, report, log);
  FitOutcome fo = FitRecalibration(ctx, cases, files, report, log);
  ValidateRecalibration(ctx, cases, cfg.global, cfg.cross_validate, &fo, report, log);
  AddRecordedRunCosts(files, report);
  WriteVerdict(ctx, *report, &fo.refit);
  report->total_wall_s = Seconds(t_start);
  WriteRecalibrationReport(ctx, report);
  data::WriteTextFileAtomic(dir / "adaptive.md",
                            AdaptiveMarkdown(cfg, rows, ref, Seconds(t_start), notes));
  return status != 0 || !report->failed_runs.empty() ? 1 : 0;
}

}  // namespace impactfit::pipeline
