// Each subcommand lives in its own file and registers itself here: it adds a
// CLI11 subcommand whose callback stores the function to run after parsing.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace impactfit::apps {

using Runner = std::function<int()>;  // returns the process exit code

void AddPredictCommand(CLI::App& app, Runner* runner);
void AddCheckCommand(CLI::App& app, Runner* runner);
void AddIngestCommand(CLI::App& app, Runner* runner);
void AddFitCommand(CLI::App& app, Runner* runner);
void AddSynthesizeCommand(CLI::App& app, Runner* runner);
void AddExtractCommand(CLI::App& app, Runner* runner);
void AddValidateCommand(CLI::App& app, Runner* runner);
void AddSimulateCommand(CLI::App& app, Runner* runner);
void AddExportCommand(CLI::App& app, Runner* runner);
void AddCampaignCommand(CLI::App& app, Runner* runner);
void AddWaveSpeedCommand(CLI::App& app, Runner* runner);
void AddRecalibrateCommand(CLI::App& app, Runner* runner);
void AddBundleCommand(CLI::App& app, Runner* runner);
void AddDesignCommand(CLI::App& app, Runner* runner);

}  // namespace impactfit::apps
