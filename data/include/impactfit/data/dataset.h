// ImpactFit datasets: one HDF5 file per run (DEM, flume, field or synthetic),
// schema "impactfit.dataset", version kDatasetSchemaVersion. The layout is
// documented in docs/dataset-format.md; this header is the C++ view of it and
// leaks no HDF5 type.
//
// Writing is atomic in two ways. The file is written under a temporary name
// in the destination folder and renamed onto the destination only by
// Commit(); and the root attribute `complete` = 1 is written last, just
// before the rename. ReadDataset() rejects any file without that mark, so a
// temporary file that survived a crash (or was copied mid-write) never reads
// as complete.
//
// Units: every array is SI (time s, lengths m, velocities m/s, energies J)
// except forces on the wall, which are per unit width in kN/m (docs/model.md).
// Every dataset in the file carries a `unit` attribute ("1" when
// dimensionless); channels ingested from measurement files also carry the
// unit they had in the source file (`source_unit`).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "impactfit/fit/loading_function.h"
#include "impactfit/core/error.h"

namespace impactfit::data {

inline constexpr const char* kDatasetSchema = "impactfit.dataset";
inline constexpr std::int64_t kDatasetSchemaVersion = 1;

// Names of the channels every tool knows (others are allowed).
inline constexpr const char* kForceChannel = "force_kN_per_m";            // required, kN/m
inline constexpr const char* kContactHeightChannel = "contact_height_m";  // h(t), m
inline constexpr const char* kCoordinationChannel = "coordination";       // Z(t), 1
inline constexpr const char* kKineticEnergyChannel = "kinetic_energy_J";  // J
inline constexpr const char* kEnergyAuditChannel = "energy_audit_error";  // 1 (relative)

// Where a dataset's data came from.
enum class DatasetSource { kDem, kFlume, kField, kSynthetic };
const char* ToString(DatasetSource s);
std::optional<DatasetSource> ParseDatasetSource(std::string_view s);

// A configuration or provenance parameter: integer, real or text.
using ConfigValue = std::variant<std::int64_t, double, std::string>;
using ConfigMap = std::map<std::string, ConfigValue, std::less<>>;
std::string ToString(const ConfigValue& v);

// The inputs of the case (plain values; see fit::ImpactCase for the rules).
struct CaseInputs {
  double h0_m = 0;
  double alpha0_deg = 0;
  double u0_m_per_s = 0;
  double n0 = 0;
  std::optional<double> L_m;      // mass length (unknown for some field events)
  std::optional<double> width_m;  // channel width b (DEM: 8D; flume: the channel)
  std::optional<double> D_m;      // mean grain diameter
  double rho_s_kg_per_m3 = 2600;  // grain density

  fit::ImpactCase ToImpactCase() const;
  bool operator==(const CaseInputs&) const = default;
};

// One recorded quantity against time: `components` values per sample
// (1 for scalars, 3 for vectors such as the wall force), row-major.
struct Channel {
  std::string name;  // e.g. "force_kN_per_m"
  std::string unit;  // e.g. "kN/m"; "1" if dimensionless
  std::size_t components = 1;
  std::vector<double> values;  // size = samples * components
  std::string source_unit;     // unit in the ingested file, empty for DEM data
  bool operator==(const Channel&) const = default;
};

struct TimeSeries {
  std::vector<double> t_s;  // strictly increasing
  std::vector<Channel> channels;
  // The channel of that name, or nullptr.
  const Channel* Find(std::string_view name) const {
    for (const Channel& c : channels)
      if (c.name == name) return &c;
    return nullptr;
  }
  Channel* Find(std::string_view name) {
    return const_cast<Channel*>(static_cast<const TimeSeries&>(*this).Find(name));
  }
  bool operator==(const TimeSeries&) const = default;
};

// Free-surface profile of the final deposit.
struct DepositProfile {
  std::vector<double> x_m;
  std::vector<double> z_m;
  bool operator==(const DepositProfile&) const = default;
};

// The grains at one instant: the packing at t = 0 (enough to replay the run
// elsewhere) or the state at the end of a run.
struct ParticleState {
  std::vector<std::array<double, 3>> positions_m;
  std::vector<double> radii_m;
  std::vector<std::array<double, 3>> velocities_m_per_s;
  double time_s = 0;  // when the state was taken
  bool operator==(const ParticleState&) const = default;
};
using InitialPacking = ParticleState;

// One processing step applied to the data, in order.
struct ProvenanceStep {
  std::string step;      // e.g. "read_csv", "baseline_removal", "lowpass"
  ConfigMap parameters;  // everything needed to repeat (or undo) it
  bool operator==(const ProvenanceStep&) const = default;
};

struct Dataset {
  // Root attributes. tool_version, git_revision and created_utc are stamped
  // by the writer (this build, now) and filled in by the reader.
  std::string id;  // case id or file stem
  DatasetSource source = DatasetSource::kDem;
  std::string tool_version;
  std::string git_revision;
  std::string created_utc;  // ISO 8601, e.g. 2026-12-12T07:14:57Z
  std::string stop_reason;  // DEM: why the run ended; empty when not applicable
  ConfigMap config;         // every input and setting, so the run can be repeated
  CaseInputs inputs;

  TimeSeries series;                     // processed (what every tool reads)
  std::optional<TimeSeries> raw_series;  // as ingested, before pre-processing
  std::optional<DepositProfile> deposit;
  std::optional<double> h_res_m;
  std::optional<ParticleState> packing;      // /initial_packing, t = 0
  std::optional<ParticleState> final_state;  // /final_state, the end of a DEM run
  std::vector<ProvenanceStep> provenance;

  // "field = value; must be ..." for every schema rule the content breaks.
  Violations Validate() const;
  bool operator==(const Dataset&) const = default;
};

// Writes a dataset atomically. Typical use:
//   DatasetWriter w(path); w.Write(ds); w.Commit();
// Destroying the writer before Commit() removes the temporary file and
// leaves no destination file.
class DatasetWriter {
 public:
  explicit DatasetWriter(std::filesystem::path destination);
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  // Validates (InputError listing every violation) and writes everything but
  // the completeness mark; the file is flushed to the temporary path.
  void Write(const Dataset& dataset);
  // Writes `complete` = 1, closes and renames onto the destination.
  void Commit();
  const std::filesystem::path& temp_path() const;
  const std::filesystem::path& destination() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Write + Commit.
void WriteDataset(const std::filesystem::path& path, const Dataset& dataset);

// Reads and validates a dataset. Throws InputError with a one-line message
// naming the file (and the HDF5 path) for a missing, non-HDF5, corrupt,
// foreign, incomplete or newer-schema file.
Dataset ReadDataset(const std::filesystem::path& path);

// Cheap check for resuming campaigns: true if `path` is an ImpactFit
// dataset of a supported version with the completeness mark, without
// reading its arrays. Otherwise false, with the reason (the one-line
// message ReadDataset would give) in *why when given.
bool IsCompleteDataset(const std::filesystem::path& path, std::string* why = nullptr);

// Current UTC time as ISO 8601 ("YYYY-MM-DDTHH:MM:SSZ").
std::string NowUtcIso8601();

}  // namespace impactfit::data
