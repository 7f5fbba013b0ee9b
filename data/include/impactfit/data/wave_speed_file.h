// Results of the confined test (`wave-speed`, impact/confined_test.h) kept
// on disk by `campaign`: one JSON file per porosity (DIR/wave_speed/n0_<n0>.json)
// and an index of them (DIR/wave_speed/index.csv), both written atomically.
//
// File: {"schema": "impactfit.wave_speed", "schema_version": 1, "n0", "preset",
// "um_impulse_m_per_s", "um_impulse_std_error_m_per_s", "um_front_m_per_s",
// "um_front_std_error_m_per_s", "measures": {...}, "config": {...}}.
// `config` holds every input and setting of the test (so it can be repeated
// with `wave-speed`), `measures` the diagnostics (plateau force, trend,
// agreement, particles, wall time).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "impactfit/data/dataset.h"

namespace impactfit::data {

struct WaveSpeedResult {
  double n0 = 0.0;
  std::string preset;
  double um_impulse_m_per_s = 0.0, um_impulse_std_error_m_per_s = 0.0;
  double um_front_m_per_s = 0.0, um_front_std_error_m_per_s = 0.0;
  ConfigMap measures;
  ConfigMap config;
};

// "n0_0.45.json": the porosity in its shortest round-trip form.
std::string WaveSpeedFileName(double n0);

void WriteWaveSpeedResult(const std::filesystem::path& path, const WaveSpeedResult& result);
// Throws InputError naming the file and the key for a missing, malformed or
// non-positive entry.
WaveSpeedResult ReadWaveSpeedResult(const std::filesystem::path& path);

// Index columns: n0, preset, status ("done", "complete" = reused by --resume,
// "failed", "pending", "running"), the four u_m numbers, wall_s, file
// (relative to the index's folder); numbers empty when unknown.
struct WaveSpeedIndexRow {
  double n0 = 0.0;
  std::string preset, status;
  std::optional<double> um_impulse_m_per_s, um_impulse_std_error_m_per_s;
  std::optional<double> um_front_m_per_s, um_front_std_error_m_per_s;
  std::optional<double> wall_s;
  std::string file;
};

inline constexpr const char* kWaveSpeedIndexHeader =
    "n0,preset,status,um_impulse_m_per_s,um_impulse_std_error_m_per_s,um_front_m_per_s,"
    "um_front_std_error_m_per_s,wall_s,file";

void WriteWaveSpeedIndex(const std::filesystem::path& path, const std::vector<WaveSpeedIndexRow>& rows);

}  // namespace impactfit::data
