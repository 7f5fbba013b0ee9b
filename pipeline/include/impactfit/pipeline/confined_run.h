// Shared glue of `wave-speed` and `campaign` for the confined test
// (impact/confined_test.h): its presets, the strict parsing of its options
// into an impact::ConfinedTestConfig, and its result as JSON (the
// `wave-speed --json` keys) or as a data::WaveSpeedResult (the file that
// `campaign` keeps per porosity).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "impactfit/data/wave_speed_file.h"
#include "impactfit/impact/confined_test.h"

namespace impactfit::pipeline {

// Options as text, parsed strictly so that every error names its option.
// Empty: the preset's or the test's default; the preset is quick unless
// given, as for every command.
struct ConfinedTestOptions {
  std::string n0, preset = "quick", stiffness_rule, D, u0 = "8", h0, L, threads = "0", seed = "1";
  std::string gravity, base_friction, arrival_fraction;
};

// "quick or paper".
std::string ConfinedPresetNames();
bool IsConfinedPreset(const std::string& name);

// Throws InputError with one line per problem (option, value, accepted range).
impact::ConfinedTestConfig ResolveConfinedTest(const ConfinedTestOptions& options);

// The `wave-speed --json` object (README keys um_impulse_m_per_s,
// um_front_m_per_s and the diagnostics); `series` adds the f(t) record.
nlohmann::json ConfinedResultJson(const impact::ConfinedTestConfig& config,
                                  const impact::ConfinedTestResult& result,
                                  const std::string& preset, double wall_s, bool series);

// The same result for data::WriteWaveSpeedResult: the u_m numbers, the
// scalar diagnostics (measures) and every input and setting (config).
data::WaveSpeedResult ToWaveSpeedResult(const impact::ConfinedTestConfig& config,
                                        const impact::ConfinedTestResult& result,
                                        const std::string& preset, double wall_s);

}  // namespace impactfit::pipeline
