#include "case_options.h"

#include <cmath>
#include <iostream>

#include "impactfit/core/error.h"
#include "impactfit/data/campaign_file.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/paths.h"
#include "impactfit/data/text_table.h"

namespace impactfit::apps {

void AddCaseOptions(CLI::App* cmd, CaseOptions* o) {
  cmd->add_option("--h0", o->h0, "Flow height h0 [m], > 0")
      ->type_name("M");
  cmd->add_option("--alpha0", o->alpha0, "Front inclination alpha0 [deg], in (0, 90]")
      ->type_name("DEG");
  cmd->add_option("--u0", o->u0, "Impact velocity u0 [m/s], > 0")
      ->type_name("M/S");
  cmd->add_option("--n0", o->n0, "Porosity n0 [-], in (0, 1)")
      ->type_name("X");
  cmd->add_option("--L", o->L, "Mass length L [m] (validity domain only)")
      ->type_name("M");
  cmd->add_option("--D", o->D, "Mean grain diameter D [m] (validity domain only)")
      ->type_name("M");
  cmd->add_option("--rho-s", o->rho_s, "Grain density rho_s [kg/m^3] (default 2600)")
      ->type_name("KG/M3");
  cmd->add_option("--um", o->um,
                  "Compression-wave velocity u_m [m/s] (default: the coefficient file's, 160)")
      ->type_name("M/S");
  cmd->add_option("--case", o->case_id,
                  "Take the inputs from a campaign row: a row id (C22) or a Table 3 tag (T01)")
      ->type_name("ID");
  cmd->add_option("--campaign", o->campaign, "Campaign file for --case (default: paper80.csv)")
      ->type_name("FILE");
  cmd->add_option("--coeffs", o->coeffs,
                  "Coefficient file (JSON, as written by `impactfit fit`; default: published)")
      ->type_name("FILE");
}

ResolvedCase ResolveCase(const CaseOptions& o) {
  ResolvedCase r;
  Violations v;
  auto number = [&v](const std::string& option, const std::string& text) {
    return ParseOptionalNumber(option, text, &v);
  };
  const auto h0 = number("--h0", o.h0), alpha0 = number("--alpha0", o.alpha0),
             u0 = number("--u0", o.u0), n0 = number("--n0", o.n0), L = number("--L", o.L),
             D = number("--D", o.D), rho_s = number("--rho-s", o.rho_s), um = number("--um", o.um);
  if (!o.case_id.empty()) {
    if (!o.h0.empty() || !o.alpha0.empty() || !o.u0.empty() || !o.n0.empty() || !o.L.empty())
      v.Add("--case: give either --case or the inputs --h0 --alpha0 --u0 --n0 [--L], not both");
    v.ThrowIfAny();
    const std::filesystem::path path =
        o.campaign.empty() ? data::DefaultCampaignPath() : std::filesystem::path(o.campaign);
    const auto cases = data::ReadCampaign(path);
    const auto& c = data::FindCase(cases, o.case_id, path);
    r.impact.h0_m = c.h0_m;
    r.impact.alpha0_deg = c.alpha0_deg;
    r.impact.u0_m_per_s = c.u0_m_per_s;
    r.impact.n0 = c.n0;
    r.impact.L_m = c.L_m;
    r.label = c.tag.empty() ? c.id : c.tag + " (" + c.id + ")";
  } else {
    if (!o.campaign.empty()) v.Add("--campaign: only meaningful with --case");
    auto require = [&v](const char* option, const std::string& text, const char* what) {
      if (text.empty()) v.Add(std::string(option) + ": required (" + what + "), or give --case");
    };
    require("--h0", o.h0, "flow height in m, > 0");
    require("--alpha0", o.alpha0, "front inclination in deg, (0, 90]");
    require("--u0", o.u0, "impact velocity in m/s, > 0");
    require("--n0", o.n0, "porosity, (0, 1)");
    // Inputs that are missing or failed to parse stay at a valid placeholder
    // so that Validate() below reports only the real range violations.
    r.impact.h0_m = h0.value_or(1.0);
    r.impact.alpha0_deg = alpha0.value_or(45.0);
    r.impact.u0_m_per_s = u0.value_or(1.0);
    r.impact.n0 = n0.value_or(0.5);
    r.impact.L_m = L;
    r.label = "explicit inputs";
  }
  r.impact.D_m = D;
  if (rho_s) r.impact.rho_s_kg_per_m3 = *rho_s;
  v.Append(r.impact.Validate());
  if (um && !(*um > 0.0)) v.Add("--um = " + o.um + "; must be > 0 (m/s)");
  v.ThrowIfAny();

  r.coefficients = LoadCaseCoefficients(o, um, &r.coefficients_path);
  return r;
}

fit::CoefficientSet LoadCaseCoefficients(const CaseOptions& o, const std::optional<double>& um,
                                         std::string* path) {
  const std::filesystem::path coeffs =
      o.coeffs.empty() ? data::PublishedCoefficientsPath() : std::filesystem::path(o.coeffs);
  fit::CoefficientSet set = ReadPredictionCoefficients(coeffs);
  *path = coeffs.string();
  if (um) set.material.SetCaseUm(*um);
  return set;
}

CLI::Option* AddContactHeightOption(CLI::App* cmd, std::string* shape, const std::string& what,
                                    bool with_hyperbolic) {
  std::vector<std::string> names = {"exponential", "tbar"};
  if (with_hyperbolic) names.insert(names.begin() + 1, "hyperbolic");
  return cmd->add_option("--contact-height", *shape, what)->check(CLI::IsMember(names));
}

fit::ContactHeightShape ResolveContactHeight(const std::string& given,
                                             const fit::CoefficientSet& set,
                                             const std::string& coefficients_path) {
  if (given.empty()) return set.contact_height_shape;
  const auto shape = fit::ContactHeightShapeByName(given);
  if (!shape)
    throw InputError("--contact-height = " + given +
                     "; must be exponential, hyperbolic or tbar (the form of Eq. 17)");
  if (*shape != set.contact_height_shape && set.contact_height_shape_stated)
    std::cerr << "warning: --contact-height " << given << " differs from " << coefficients_path
              << "'s contact_height_shape "
              << fit::ContactHeightShapeName(set.contact_height_shape)
              << " (the form its b law was fitted for); " << given << " is used\n";
  return *shape;
}

fit::CoefficientSet ReadPredictionCoefficients(const std::filesystem::path& path) {
  data::CoefficientFile file = data::ReadCoefficientFile(path, /*allow_missing_values=*/true);
  for (const auto& rec : file.records) {
    const auto id = fit::CoefficientByName(rec.name);
    if (!id || std::isfinite(file.set[*id])) continue;
    file.set[*id] = rec.published;
    std::cerr << "warning: " << path.string() << ": " << rec.name << " has no fitted value ("
              << (rec.reason.empty() ? std::string("no value") : rec.reason)
              << "); its published value " << rec.published << " is used\n";
  }
  if (!file.set.fitness.for_design)
    std::cerr << "warning: " << path.string() << " is not for design: "
              << (file.set.fitness.verdict.empty() ? std::string("its recalibration says so")
                                                   : file.set.fitness.verdict)
              << "\n";
  return file.set;
}

}  // namespace impactfit::apps
