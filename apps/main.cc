// impactfit: one binary, one subcommand per file (see commands.h).
// Exit codes: 0 success, 1 runtime failure, 2 bad input or usage,
// 3 `check`: outside the validity domain.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include "commands.h"
#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/core/version.h"

namespace {

constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;

}  // namespace

int main(int argc, char** argv) noexcept {
  try {
    CLI::App app{"ImpactFit: impact loading functions of dry granular flows on rigid barriers.\n"
                 "SI units; forces per unit width in kN/m."};
    app.set_version_flag("--version", std::string(impactfit::kVersion) + " (" +
                                          impactfit::kGitRevision + ")");
    app.require_subcommand(1);
    impactfit::apps::Runner runner;
    impactfit::apps::AddPredictCommand(app, &runner);
    impactfit::apps::AddCheckCommand(app, &runner);
    impactfit::apps::AddIngestCommand(app, &runner);
    impactfit::apps::AddFitCommand(app, &runner);
    impactfit::apps::AddSynthesizeCommand(app, &runner);
    impactfit::apps::AddExtractCommand(app, &runner);
    impactfit::apps::AddValidateCommand(app, &runner);
    impactfit::apps::AddSimulateCommand(app, &runner);
    impactfit::apps::AddExportCommand(app, &runner);
    impactfit::apps::AddCampaignCommand(app, &runner);
    impactfit::apps::AddWaveSpeedCommand(app, &runner);
    impactfit::apps::AddRecalibrateCommand(app, &runner);
    impactfit::apps::AddBundleCommand(app, &runner);
    impactfit::apps::AddDesignCommand(app, &runner);
    try {
      app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
      return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
      return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
      return app.exit(e);
    } catch (const CLI::ParseError& e) {
      std::string msg = e.what();
      std::cerr << "error: " << msg << " (see --help)\n";
      return kExitUsage;
    }
    return runner ? runner() : kExitUsage;
  } catch (const impactfit::InputError& e) {
    impactfit::PrintErrorLines(std::cerr, e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    impactfit::PrintErrorLines(std::cerr, e.what());
    return kExitRuntime;
  } catch (...) {
    std::cerr << "error: unknown failure\n";
    return kExitRuntime;
  }
}
