#include "report.h"

#include <cmath>
#include <cstdio>
#include <iostream>

#include "impactfit/core/version.h"

namespace impactfit::apps {

nlohmann::json ValidityJson(const fit::ValidityReport& r) {
  nlohmann::json conditions = nlohmann::json::array();
  for (const auto& c : r.conditions) {
    conditions.push_back({{"name", c.name},
                          {"expression", c.expression},
                          {"value", std::isfinite(c.value) ? nlohmann::json(c.value) : nullptr},
                          {"limit", c.limit},
                          {"status", fit::ToString(c.status)},
                          {"note", c.note}});
  }
  // "inside" as the exit code of `check` says it (0: no condition fails);
  // "verdict" tells a full pass from one where some conditions could not
  // be checked, as the text does.
  return {{"inside", !r.AnyFail()},
          {"verdict", r.AnyFail() ? "outside" : (r.AnyUnknown() ? "inside_where_checked" : "inside")},
          {"any_fail", r.AnyFail()},
          {"any_unknown", r.AnyUnknown()},
          {"conditions", conditions},
          {"assumptions", r.assumptions}};
}

void AddSchema(nlohmann::json* j, const std::string& command) {
  (*j)["schema"] = "impactfit." + command;
  (*j)["schema_version"] = 1;
  (*j)["tool_version"] = std::string(kVersion);
}

void PrintValidity(std::ostream& out, const fit::ValidityReport& r) {
  out << "validity domain (paper §4.2):\n";
  char line[256];
  for (const auto& c : r.conditions) {
    const std::string value = std::isfinite(c.value) ? std::to_string(c.value) : "-";
    std::snprintf(line, sizeof line, "  %-8s %-16s %-12s %-22s %s\n", fit::ToString(c.status),
                  c.name.c_str(), value.c_str(), c.limit.c_str(), c.note.c_str());
    out << line;
  }
  for (const auto& a : r.assumptions) out << "  assumed  " << a << '\n';
  if (r.AnyFail())
    out << "  => OUTSIDE the validity domain: the prediction is an extrapolation\n";
  else if (r.AnyUnknown())
    out << "  => inside for every condition checked; some could not be checked (see above)\n";
  else
    out << "  => inside the validity domain\n";
}

void AddQuietFlag(CLI::App* cmd, bool* quiet) {
  cmd->add_flag("-q,--quiet", *quiet,
                "Print only what --json, -o - or --plan ask for, and warnings and errors; no "
                "tables, summaries or progress (the exit code says how it went)");
}

std::ostream& TextOut(bool quiet) {
  // An ostream without a buffer sets badbit and writes nothing.
  static std::ostream dropped(nullptr);
  return quiet ? dropped : std::cout;
}

namespace {

CLI::Option* MarkDeprecated(CLI::App* cmd, CLI::Option* now, CLI::Option* alias,
                            const std::string& why) {
  const std::string warning = "warning: " + cmd->get_name() + " " + alias->get_name() +
                              " is deprecated: use " + now->get_name() +
                              (why.empty() ? "" : " (" + why + ")") + "\n";
  return alias->excludes(now)->group("Deprecated")->each([warning](const std::string&) {
    std::cerr << warning;
  });
}

}  // namespace

CLI::Option* AddDeprecatedAlias(CLI::App* cmd, CLI::Option* now, const std::string& old_name,
                                std::string* target, const std::string& why) {
  CLI::Option* alias = cmd->add_option(old_name, *target, "Old spelling of " + now->get_name());
  alias->type_name(now->get_type_name());
  return MarkDeprecated(cmd, now, alias, why);
}

CLI::Option* AddDeprecatedAlias(CLI::App* cmd, CLI::Option* now, const std::string& old_name,
                                bool* target, const std::string& why) {
  return MarkDeprecated(cmd, now, cmd->add_flag(old_name, *target, "Old spelling of " + now->get_name()),
                        why);
}

}  // namespace impactfit::apps
