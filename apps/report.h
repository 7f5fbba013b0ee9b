// Presentation helpers shared by the subcommands (stdout tables and JSON).
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "impactfit/fit/validity.h"

namespace impactfit::apps {

nlohmann::json ValidityJson(const fit::ValidityReport& r);
// The keys every JSON output of a command carries: "schema"
// ("impactfit.<command>"), "schema_version" (1) and "tool_version".
void AddSchema(nlohmann::json* j, const std::string& command);
void PrintValidity(std::ostream& out, const fit::ValidityReport& r);

}  // namespace impactfit::apps
