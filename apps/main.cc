// impactfit: one binary, one subcommand per file (see commands.h).
// Exit codes: 0 success, 1 runtime failure, 2 bad input or usage,
// 3 `check`: outside the validity domain.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "commands.h"
#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/core/version.h"

namespace {

constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;

// Levenshtein distance (for "did you mean").
std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// A first word that names no command: one error line naming it, the
// closest command when it is a near miss (at most 2 edits), and the list.
int UnknownCommand(const CLI::App& app, const std::string& word) {
  std::string names, closest;
  std::size_t best = 3;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    const std::string& name = sub->get_name();
    names += (names.empty() ? "" : ", ") + name;
    if (const std::size_t d = EditDistance(word, name); d < best) {
      best = d;
      closest = name;
    }
  }
  std::cerr << "error: unknown command '" << word << "'"
            << (closest.empty() ? "" : "; did you mean '" + closest + "'?") << " (commands: " << names
            << ")\n";
  return kExitUsage;
}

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
    // A bare `impactfit`: the usage, on stderr, exit 2 (a usage error).
    if (argc < 2) {
      std::cerr << app.help();
      return kExitUsage;
    }
    if (const std::string first = argv[1]; !first.empty() && first[0] != '-') {
      bool known = false;
      for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
        known = known || sub->check_name(first);
      if (!known) return UnknownCommand(app, first);
    }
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
