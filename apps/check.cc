// `impactfit check`: is a case inside the loading function's validity domain?
// Exit 0 inside (every checkable condition passes), 3 outside.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "case_options.h"
#include "commands.h"
#include "impactfit/fit/validity.h"
#include "report.h"

namespace impactfit::apps {
namespace {

constexpr int kExitOutside = 3;

struct CheckConfig {
  bool quiet = false;  // --quiet (report.h)
  CaseOptions inputs;
  std::string shape;  // --contact-height; empty: the coefficient file's
  bool json = false;
};

int RunCheck(const CheckConfig& cfg) {
  const ResolvedCase rc = ResolveCase(cfg.inputs);
  fit::ValidityReport r = fit::CheckValidity(rc.impact, rc.coefficients.domain);
  const fit::ContactHeightShape shape =
      ResolveContactHeight(cfg.shape, rc.coefficients, rc.coefficients_path);
  if (shape == fit::ContactHeightShape::kPerTBar) {
    // b per unit t_bar: the function is undefined where t_bar = 0.
    const bool ok = rc.impact.alpha0_deg < 90.0;
    r.conditions.push_back({"Eq. 17 tbar", "alpha0 < 90 deg", rc.impact.alpha0_deg,
                            "< 90 deg", ok ? fit::ConditionStatus::kPass : fit::ConditionStatus::kFail,
                            "Eq. 17 per unit t_bar; t_bar = 0 at alpha0 = 90 (Eq. 2)"});
  }
  if (cfg.json) {
    nlohmann::json j = ValidityJson(r);
    j["case"] = rc.label;
    j["coefficients"] = rc.coefficients_path;
    AddSchema(&j, "check");
    std::cout << j.dump(2) << '\n';
  } else {
    TextOut(cfg.quiet) << rc.label << ": h0 = " << rc.impact.h0_m
                       << " m, alpha0 = " << rc.impact.alpha0_deg
                       << " deg, u0 = " << rc.impact.u0_m_per_s << " m/s, n0 = " << rc.impact.n0
                       << '\n';
    PrintValidity(TextOut(cfg.quiet), r);
  }
  return r.AnyFail() ? kExitOutside : 0;
}

}  // namespace

void AddCheckCommand(CLI::App& app, Runner* runner) {
  auto cfg = std::make_shared<CheckConfig>();
  CLI::App* cmd = app.add_subcommand(
      "check", "Validity domain of the loading function for a case (exit 0 inside, 3 outside)");
  AddCaseOptions(cmd, &cfg->inputs);
  AddContactHeightOption(cmd, &cfg->shape,
                         "Form of the reconstructed Eq. 17 the coefficients are for (default: "
                         "the coefficient file's contact_height_shape); tbar adds the condition "
                         "alpha0 < 90 deg",
                         /*with_hyperbolic=*/true);
  cmd->add_flag("--json", cfg->json, "Print the conditions as JSON");
  AddQuietFlag(cmd, &cfg->quiet);
  cmd->callback([cfg, runner] { *runner = [cfg] { return RunCheck(*cfg); }; });
}

}  // namespace impactfit::apps
