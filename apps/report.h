// Presentation helpers shared by the subcommands (stdout tables and JSON).
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>

#include "impactfit/fit/validity.h"

namespace impactfit::apps {

nlohmann::json ValidityJson(const fit::ValidityReport& r);
void PrintValidity(std::ostream& out, const fit::ValidityReport& r);

}  // namespace impactfit::apps
