// resolution_study: the DEM resolution study (what it runs
// and computes: resolution_study.h and resolution_table.h).
//
// Usage: resolution_study [-o DIR] [--cases T01,high,low]
//                         [--d-over-h0 0.2,0.133,0.1,0.067,0.05]
//                         [--safety 0.1,0.3 | none] [--safety-at 0.067]
//                         [--seeds 1,2] [--jobs 2] [--t-end S] [--plan]
// Exit 0 done, 1 a run failed (the others are in the tables), 2 bad input.
#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "resolution_study.h"

namespace {

using impactfit::InputError;
using impactfit::Violations;

std::vector<std::string> Split(const std::string& list) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos <= list.size()) {
    const std::size_t comma = list.find(',', pos);
    out.push_back(list.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos));
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return out;
}

std::vector<double> Numbers(const std::string& option, const std::string& list, Violations* v) {
  std::vector<double> out;
  for (const std::string& t : Split(list)) {
    double x = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), x);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size() || !std::isfinite(x))
      v->Add(option + " = '" + list + "': '" + t + "' is not a finite number");
    else
      out.push_back(x);
  }
  return out;
}

std::vector<std::uint64_t> Seeds(const std::string& list, Violations* v) {
  std::vector<std::uint64_t> out;
  for (const std::string& t : Split(list)) {
    std::uint64_t x = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), x);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size())
      v->Add("--seeds = '" + list + "': '" + t + "' is not an integer >= 0");
    else
      out.push_back(x);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) noexcept {
  try {
    CLI::App app{"DEM resolution study: T01 and a high- and a low-energy variant "
                 "at several D/h0 and time-step safety factors, errors against the finest run "
                 "with the seed scatter."};
    std::string output = "resolution-study", cases = "T01,high,low",
                d_over_h0 = "0.2,0.133,0.1,0.067,0.05", safety = "0.1,0.3", safety_at = "0.067",
                seeds = "1,2", jobs = "2", t_end;
    bool plan = false, cfg_quick = false;
    const impactfit::pipeline::CampaignPlanOptions plan_defaults = impactfit::pipeline::DefaultPlanOptions("paper");
    app.add_option("-o,--output", output, "Output folder (default resolution-study/)");
    app.add_option("--cases", cases, "Cases: T01, high (alpha0 90, u0 12), low (u0 2)");
    app.add_option("--d-over-h0", d_over_h0,
                   "D/h0 values, preset paper with D = D/h0 x h0 (0.133 and 0.067 are read as "
                   "2/15 and 1/15)");
    app.add_option("--safety", safety,
                   "Extra time-step safety factors, run at --safety-at (none: no extra)");
    app.add_option("--safety-at", safety_at, "D/h0 of the safety-factor runs (default 0.067)");
    app.add_option("--seeds", seeds, "Packing seeds, the same at every resolution (default 1,2)");
    app.add_option("--jobs", jobs, "Runs at once, each with 1 OpenMP thread (default 2)");
    app.add_option("--t-end", t_end, "Time limit of every run [s] (default: the preset's rule)");
    app.add_flag("--quick", cfg_quick,
                 "Also run every case and seed at the quick preset as it is (its own D, safety, "
                 "output interval and at-rest rule): a row '(quick)' per case");
    app.add_flag("--plan", plan,
                 "Print every run's particles, particle-steps and estimated CPU time (" +
                     impactfit::FormatNumber(plan_defaults.ns_per_particle_step) +
                     " ns per particle-step x steps ratio " +
                     impactfit::FormatNumber(plan_defaults.steps_ratio) +
                     ", as campaign --plan); run nothing");
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      if (e.get_exit_code() == 0) return app.exit(e);
      std::cerr << "error: " << e.what() << " (see --help)\n";
      return 2;
    }
    Violations v;
    impactfit::bench::ResolutionStudyConfig cfg;
    cfg.output_dir = output;
    cfg.cases = Split(cases);
    cfg.d_over_h0 = Numbers("--d-over-h0", d_over_h0, &v);
    cfg.extra_safety = safety == "none" ? std::vector<double>{} : Numbers("--safety", safety, &v);
    const std::vector<double> at = Numbers("--safety-at", safety_at, &v);
    if (at.size() > 1) v.Add("--safety-at = '" + safety_at + "': one value");
    if (at.size() == 1) cfg.safety_d_over_h0 = at.front();
    cfg.seeds = Seeds(seeds, &v);
    const std::vector<double> j = Numbers("--jobs", jobs, &v);
    if (j.size() != 1 || j.front() != std::floor(j.front()) || j.front() < 1 || j.front() > 64)
      v.Add("--jobs = '" + jobs + "'; must be an integer in [1, 64]");
    else
      cfg.jobs = static_cast<int>(j.front());
    if (!t_end.empty()) {
      const std::vector<double> t = Numbers("--t-end", t_end, &v);
      if (t.size() == 1) cfg.t_end_s = t.front();
    }
    cfg.plan_only = plan;
    cfg.quick_rows = cfg_quick;
    if (!v.empty()) {  // report the range problems of the values that did parse too
      v.Append(cfg.Validate());
      v.ThrowIfAny();
    }
    return impactfit::bench::RunResolutionStudy(cfg, std::cout, std::cerr);
  } catch (const InputError& e) {
    impactfit::PrintErrorLines(std::cerr, e.what());
    return 2;
  } catch (const std::exception& e) {
    impactfit::PrintErrorLines(std::cerr, e.what());
    return 1;
  } catch (...) {
    std::cerr << "error: unknown failure\n";
    return 1;
  }
}
