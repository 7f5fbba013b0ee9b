// Conventions shared by the subcommands: JSON keys, the validity table,
// --quiet, and renamed options kept under their old spelling.
#pragma once

#include <CLI/CLI.hpp>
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

// -q/--quiet, the same on every command: nothing on standard output but
// what an option asks for (--json, -o -, --plan) and no progress lines;
// warnings and errors still go to standard error, the exit code is unchanged
// (`check --quiet` answers by its exit code alone).
void AddQuietFlag(CLI::App* cmd, bool* quiet);
// Where a command's text goes (its tables, summaries, progress and notes):
// std::cout, or with --quiet a stream that drops everything.
std::ostream& TextOut(bool quiet);

// A renamed option: `old_name` stays a spelling of `now` (the same target,
// listed under "Deprecated" in --help) that warns "warning: CMD OLD is
// deprecated: use NEW (why)" when given; both given is a usage error (exit 2).
CLI::Option* AddDeprecatedAlias(CLI::App* cmd, CLI::Option* now, const std::string& old_name,
                                std::string* target, const std::string& why = "");
CLI::Option* AddDeprecatedAlias(CLI::App* cmd, CLI::Option* now, const std::string& old_name,
                                bool* target, const std::string& why = "");

}  // namespace impactfit::apps
