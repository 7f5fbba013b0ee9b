#include "impactfit/dem/config.h"

#include <cmath>
#include <set>
#include <sstream>

#include "impactfit/core/format.h"

namespace impactfit::dem {
namespace {

void RequirePositive(Violations& v, std::string_view field, double x) {
  if (!(std::isfinite(x) && x > 0.0)) {
    v.Add(std::string(field) + " = " + FormatNumber(x, 17) + "; must be finite and > 0");
  }
}

void RequireRestitution(Violations& v, std::string_view field, double e) {
  if (!(e > 0.0 && e <= 1.0)) {
    v.Add(std::string(field) + " = " + FormatNumber(e, 17) + "; must be in (0, 1] (1 = no damping)");
  }
}

}  // namespace

std::string_view ToString(StiffnessRule rule) {
  switch (rule) {
    case StiffnessRule::kSeries:
      return "series";
    case StiffnessRule::kMean:
      return "mean";
    case StiffnessRule::kConstant:
      return "constant";
  }
  return "?";
}

std::optional<StiffnessRule> StiffnessRuleFromString(std::string_view name) {
  if (name == "series") return StiffnessRule::kSeries;
  if (name == "mean") return StiffnessRule::kMean;
  if (name == "constant") return StiffnessRule::kConstant;
  return std::nullopt;
}

Violations MaterialConfig::Validate() const {
  Violations v;
  RequirePositive(v, "density_kg_per_m3", density_kg_per_m3);
  RequirePositive(v, "normal_stiffness_per_diameter_Pa", normal_stiffness_per_diameter_Pa);
  RequirePositive(v, "shear_stiffness_per_diameter_Pa", shear_stiffness_per_diameter_Pa);
  if (!(std::isfinite(grain_friction) && grain_friction >= 0.0)) {
    v.Add("grain_friction = " + FormatNumber(grain_friction, 17) + "; must be finite and >= 0");
  }
  const int rule = static_cast<int>(stiffness_rule);
  if (rule < 0 || rule > 2) {
    v.Add("stiffness_rule = " + std::to_string(rule) + "; must be series, mean or constant");
  }
  RequireRestitution(v, "normal_restitution", normal_restitution);
  RequireRestitution(v, "tangential_restitution", tangential_restitution);
  return v;
}

Violations EngineConfig::Validate() const {
  Violations v;
  v.Append(material.Validate(), "material.");
  if (!IsFinite(gravity_m_per_s2)) {
    v.Add("gravity_m_per_s2 = (" + FormatNumber(gravity_m_per_s2.x, 17) + ", " + FormatNumber(gravity_m_per_s2.y, 17) +
          ", " + FormatNumber(gravity_m_per_s2.z, 17) + "); must be finite");
  }
  RequirePositive(v, "time_step_safety", time_step_safety);
  RequirePositive(v, "skin_m", skin_m);
  if (reorder_every_rebuilds < 0) {
    v.Add("reorder_every_rebuilds = " + std::to_string(reorder_every_rebuilds) +
          "; must be >= 0 (0 = never)");
  }
  if (!(max_overlap_fraction > 0.0 && max_overlap_fraction < 1.0)) {
    v.Add("max_overlap_fraction = " + FormatNumber(max_overlap_fraction, 17) + "; must be in (0, 1)");
  }
  RequirePositive(v, "output_interval_s", output_interval_s);
  if (threads < 0) v.Add("threads = " + std::to_string(threads) + "; must be >= 0 (0 = default)");
  std::set<std::string> names;
  auto check_name = [&](const std::string& field, const std::string& name) {
    if (name.empty()) {
      v.Add(field + " = \"\"; must be a non-empty name");
    } else if (!names.insert(name).second) {
      v.Add(field + " = \"" + name + "\"; must be unique among probe names");
    }
  };
  for (std::size_t k = 0; k < probes.contact_heights.size(); ++k) {
    check_name("probes.contact_heights[" + std::to_string(k) + "].name",
               probes.contact_heights[k].name);
  }
  for (std::size_t k = 0; k < probes.coordination.size(); ++k) {
    const auto& c = probes.coordination[k];
    const std::string f = "probes.coordination[" + std::to_string(k) + "]";
    check_name(f + ".name", c.name);
    RequirePositive(v, f + ".radius_m", c.radius_m);
    if (!IsFinite(c.centre_m)) v.Add(f + ".centre_m = non-finite; must be finite");
  }
  return v;
}

Violations StopRules::Validate() const {
  Violations v;
  RequirePositive(v, "end_time_s", end_time_s);
  if (!(at_rest_fraction >= 0.0 && at_rest_fraction < 1.0)) {
    v.Add("at_rest_fraction = " + FormatNumber(at_rest_fraction, 17) + "; must be in [0, 1) (0 = disabled)");
  }
  if (!(std::isfinite(at_rest_duration_s) && at_rest_duration_s >= 0.0)) {
    v.Add("at_rest_duration_s = " + FormatNumber(at_rest_duration_s, 17) + "; must be finite and >= 0");
  }
  return v;
}

}  // namespace impactfit::dem
