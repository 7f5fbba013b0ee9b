// design_study: how much of a DEM campaign the sequential design
// (fit/design.h) needs, measured on real DEM records. The candidates are the
// cases of a record folder (the 80 bundled paper-resolution records by
// default); "running" a case is reading its record, and its cost is the
// CPU time the record says its run took. Starting from a space-filling seed
// of the in-domain cases, each round fits the laws as `recalibrate --estimator
// staged` does (decay laws from the curves), proposes the next batch by
// D-optimal gain per CPU second, and adds it, until the CPU budget is spent.
// Each round prints: cases, CPU, the widest coefficient interval relative to
// the whole folder's fit, the leave-one-out errors over the chosen cases and
// the errors on the in-domain cases not chosen (held out). The same budget
// spent on random cases is the baseline (mean over --random-seeds draws).
//
// Usage: design_study --features FEATURES.csv [--records DIR] [--seed-cases 8]
//                     [--batch 4] [--budget-cpu-s 3600] [--random-seeds 5]
// FEATURES.csv: the feature table `impactfit recalibrate` writes
// (recalibration/features.csv) for the same records.
// Exit 0 done, 2 bad input.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <exception>
#include <filesystem>
#include <iostream>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/dataset.h"
#include "impactfit/data/features_csv.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/cross_validation.h"
#include "impactfit/fit/decay_law_fit.h"
#include "impactfit/fit/design.h"
#include "impactfit/fit/law_fits.h"
#include "impactfit/fit/validation.h"
#include "impactfit/pipeline/feature_sources.h"

namespace {

namespace fs = std::filesystem;
using namespace impactfit;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Study {
  std::vector<fit::CaseFeatures> cases;  // in-domain, usable
  std::vector<fit::CaseRecord> records;
  std::vector<double> cpu_s;
  fit::CoefficientSet published;
  fit::LawFitOptions options;
};

struct Scores {
  double nrmse = kNaN, peak = kNaN, impulse = kNaN, residual = kNaN;
  int n = 0;
};

Scores LooScores(const Study& s, const std::vector<std::size_t>& chosen) {
  std::vector<fit::CaseFeatures> c;
  std::vector<fit::CaseRecord> r;
  for (std::size_t i : chosen) {
    c.push_back(s.cases[i]);
    r.push_back(s.records[i]);
  }
  const fit::CrossValidationResult cv = fit::LeaveOneOut(c, r, s.published, s.options);
  return {cv.mean_nrmse_refitted, cv.mean_abs_peak_error_refitted,
          cv.mean_abs_impulse_error_refitted, cv.mean_abs_residual_error_refitted, cv.compared};
}

Scores HeldOutScores(const Study& s, const fit::CoefficientSet& set,
                     const std::vector<std::size_t>& chosen) {
  Scores out{0, 0, 0, 0, 0};
  int nres = 0;
  for (std::size_t i = 0; i < s.cases.size(); ++i) {
    if (std::find(chosen.begin(), chosen.end(), i) != chosen.end()) continue;
    try {
      const fit::LoadingFunction lf(s.cases[i].impact, set, set.contact_height_shape);
      const auto& f = s.cases[i].f_res_kN_per_m;
      const fit::CurveComparison c = fit::CompareWithRecord(
          lf, s.records[i].t_s, s.records[i].f_kN_per_m,
          f.usable() && s.cases[i].at_rest ? std::optional<double>(f.value) : std::nullopt);
      out.nrmse += c.nrmse;
      out.peak += std::abs(c.peak_error);
      out.impulse += std::abs(c.impulse_error);
      if (c.residual_error) {
        out.residual += std::abs(*c.residual_error);
        ++nres;
      }
      ++out.n;
    } catch (const InputError&) {
    }
  }
  if (out.n) {
    out.nrmse /= out.n;
    out.peak /= out.n;
    out.impulse /= out.n;
  }
  out.residual = nres ? out.residual / nres : kNaN;
  return out;
}

fit::FitChainResult Fit(const Study& s, const std::vector<std::size_t>& chosen) {
  std::vector<fit::CaseFeatures> c;
  std::vector<fit::CaseRecord> r;
  for (std::size_t i : chosen) {
    c.push_back(s.cases[i]);
    r.push_back(s.records[i]);
  }
  return fit::FitLawsToRecords(c, r, s.published, s.options);
}

fit::CoefficientSet SetOf(const Study& s, const fit::FitChainResult& r,
                          const std::vector<std::size_t>& chosen) {
  std::vector<fit::CaseFeatures> c;
  for (std::size_t i : chosen) c.push_back(s.cases[i]);
  fit::CoefficientSet set = fit::FittedCoefficientSet(r, s.published, c, "design study");
  set.domain = s.published.domain;
  return set;
}


// The largest width ratio over the coefficients the full fit identifies
// (infinite where the subset does not identify one), and which.
std::pair<double, std::string> WorstRatio(const std::array<double, fit::kNumCoefficients>& w,
                                          const std::array<double, fit::kNumCoefficients>& full) {
  double worst = 0;
  std::string name;
  for (std::size_t j = 0; j < w.size(); ++j) {
    if (!std::isfinite(full[j])) continue;
    const double r = std::isfinite(w[j]) ? w[j] / full[j] : kInf;
    if (r > worst) {
      worst = r;
      name = std::string(fit::CoefficientTable()[j].name);
    }
  }
  return {worst, name};
}

// The seed: fit::CheapSpaceFillingSeed over the cases with their recorded
// cost.
std::vector<std::size_t> SpaceFillingSeed(const Study& s, std::size_t k) {
  std::vector<fit::DesignCandidate> c;
  for (std::size_t i = 0; i < s.cases.size(); ++i) c.push_back({s.cases[i].id, s.cases[i].impact, s.cpu_s[i]});
  return fit::CheapSpaceFillingSeed(c, k);
}

double Cpu(const Study& s, const std::vector<std::size_t>& chosen) {
  double t = 0;
  for (std::size_t i : chosen) t += s.cpu_s[i];
  return t;
}

void PrintRow(const char* label, std::size_t n, double cpu, double total_cpu, double worst,
              const std::string& worst_name, const Scores& loo, const Scores& held) {
  std::printf("%-8s %4zu %8.0f %5.1f%% %8.2f %-14s %6.3f %6.1f %6.1f %6.1f | %6.3f %6.1f %6.1f %6.1f\n",
              label, n, cpu, 100 * cpu / total_cpu, worst, worst_name.c_str(), loo.nrmse,
              100 * loo.peak, 100 * loo.impulse, 100 * loo.residual, held.nrmse, 100 * held.peak,
              100 * held.impulse, 100 * held.residual);
}

int Run(const std::string& features_csv, const std::string& records_dir, std::size_t seed_cases,
        int batch, double budget, int random_seeds) {
  Study s;
  s.published = data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set;
  const fs::path dir = records_dir.empty() ? data::PackagedDataDir() / "records" / "paper80"
                                           : fs::path(records_dir);
  const std::vector<fit::CaseFeatures> all = data::ReadFeaturesCsv(features_csv);
  const fit::ValidityPartition part = fit::PartitionByValidity(all, s.published.domain);
  std::vector<fs::path> files;
  for (const auto& c : part.inside) files.push_back(dir / (c.id + ".h5"));
  s.cases = part.inside;
  s.records = pipeline::LoadCurves(files, s.cases, s.published.material.u_m_m_per_s, "the study").records;
  for (const fs::path& f : files) {
    double w = kNaN;
    for (const auto& p : data::ReadDataset(f).provenance)
      if (auto it = p.parameters.find("wall_s"); it != p.parameters.end())
        if (const auto* x = std::get_if<double>(&it->second)) w = *x;
    if (!(w > 0)) throw InputError(f.string() + ": records no run wall time (provenance wall_s)");
    s.cpu_s.push_back(w);
  }
  std::vector<std::size_t> everything(s.cases.size());
  std::iota(everything.begin(), everything.end(), 0);
  const double total_cpu = Cpu(s, everything);
  const fit::FitChainResult full = Fit(s, everything);
  const auto full_w = fit::IntervalWidths(full);
  const Scores full_loo = LooScores(s, everything);
  std::printf("records: %zu in-domain cases of %s, %.0f CPU s of DEM runs in all\n", s.cases.size(),
              dir.string().c_str(), total_cpu);
  std::printf("%-8s %4s %8s %6s %8s %-14s %6s %6s %6s %6s | %6s %6s %6s %6s\n", "round", "n", "CPU_s",
              "CPU", "worst_w", "(coefficient)", "LOO", "f_max", "imp", "f_res", "held", "f_max",
              "imp", "f_res");
  PrintRow("all", s.cases.size(), total_cpu, total_cpu, 1.0, "-", full_loo, Scores{});

  std::vector<std::size_t> chosen = SpaceFillingSeed(s, seed_cases);
  for (int round = 0;; ++round) {
    const fit::FitChainResult r = Fit(s, chosen);
    const fit::CoefficientSet set = SetOf(s, r, chosen);
    const auto [worst, name] = WorstRatio(fit::IntervalWidths(r), full_w);
    PrintRow(round == 0 ? "seed" : Printf("round %d", round).c_str(), chosen.size(), Cpu(s, chosen),
             total_cpu, worst, name, LooScores(s, chosen), HeldOutScores(s, set, chosen));
    std::fflush(stdout);
    const double left = budget - Cpu(s, chosen);
    if (left <= 0 || chosen.size() == s.cases.size()) break;
    std::vector<fit::DesignCandidate> cand;
    std::vector<std::size_t> index;
    for (std::size_t i = 0; i < s.cases.size(); ++i)
      if (std::find(chosen.begin(), chosen.end(), i) == chosen.end()) {
        cand.push_back({s.cases[i].id, s.cases[i].impact, s.cpu_s[i]});
        index.push_back(i);
      }
    fit::DesignOptions o;
    o.count = batch;
    o.budget_cpu_s = left;
    std::vector<fit::CaseFeatures> train;
    for (std::size_t i : chosen) train.push_back(s.cases[i]);
    const fit::DesignResult d = fit::ProposeDesign(set, train, cand, o);
    if (d.picks.empty()) break;
    for (const auto& p : d.picks) chosen.push_back(index[p.candidate]);
  }

  // Baseline: random cases for the same CPU (seed included, then random).
  const double spent = Cpu(s, chosen);
  double worst_sum = 0;
  int finite = 0;
  for (int k = 0; k < random_seeds; ++k) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(k + 1));
    std::vector<std::size_t> order(everything);
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<std::size_t> pick = SpaceFillingSeed(s, seed_cases);
    for (std::size_t i : order) {
      if (Cpu(s, pick) >= spent) break;
      if (std::find(pick.begin(), pick.end(), i) == pick.end()) pick.push_back(i);
    }
    const fit::FitChainResult r = Fit(s, pick);
    const auto [worst, name] = WorstRatio(fit::IntervalWidths(r), full_w);
    PrintRow(Printf("random%d", k + 1).c_str(), pick.size(), Cpu(s, pick), total_cpu, worst, name,
             LooScores(s, pick), HeldOutScores(s, SetOf(s, r, pick), pick));
    if (std::isfinite(worst)) {
      worst_sum += worst;
      ++finite;
    }
  }
  std::printf("\nchosen: ");
  for (std::size_t i : chosen) std::printf("%s ", s.cases[i].id.c_str());
  std::printf("\nwidth ratio per coefficient (design / all):\n");
  const auto w = fit::IntervalWidths(Fit(s, chosen));
  for (std::size_t j = 0; j < w.size(); ++j)
    std::printf("  %-14s %6.2f\n", std::string(fit::CoefficientTable()[j].name).c_str(),
                std::isfinite(full_w[j]) ? w[j] / full_w[j] : kNaN);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Sequential design measured on DEM records (fit/design.h)"};
  std::string features, records;
  std::size_t seed_cases = 8;
  int batch = 4, random_seeds = 5;
  double budget = 3600;
  app.add_option("--features", features, "recalibrate's features.csv for the records")->required();
  app.add_option("--records", records, "Record folder (default: the bundled paper80)");
  app.add_option("--seed-cases", seed_cases, "Space-filling seed size (default 8)");
  app.add_option("--batch", batch, "Cases per round (default 4)");
  app.add_option("--budget-cpu-s", budget, "CPU seconds of DEM runs to spend (default 3600)");
  app.add_option("--random-seeds", random_seeds, "Random baselines (default 5)");
  CLI11_PARSE(app, argc, argv);
  try {
    return Run(features, records, seed_cases, batch, budget, random_seeds);
  } catch (const InputError& e) {
    impactfit::PrintErrorLines(std::cerr, e.what());
    return 2;
  } catch (const std::exception& e) {
    impactfit::PrintErrorLines(std::cerr, e.what());
    return 1;
  }
}
