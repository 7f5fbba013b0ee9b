// The table of the resolution study (bench/resolution_study.cc):
// per-run records in, per case and per (D/h0, safety) the seed
// means, the seed scatter and the error against the finest run out. Pure:
// no files, no clock.
//
// Statistics. A row (case, D/h0, safety) holds n seeds with values q_1..q_n
// of a quantity (a seed whose extraction failed does not count). Its mean is
// m = sum q_i / n and its seed scatter the sample standard deviation
// sd = sqrt(sum (q_i - m)^2 / (n - 1)) (two seeds: |q_1 - q_2| / sqrt 2);
// with one seed the scatter is unknown. The reference is the row of the
// finest D/h0 of the study at the default safety factor (the preset's). The
// error of a row is e = (m - m_ref) / |m_ref|, and it is called an *error*
// only when the difference of the two means exceeds twice their combined
// standard error,
//   |m - m_ref| > 2 sqrt(sd^2 / n + sd_ref^2 / n_ref),
// i.e. a 2-sigma test that the two resolutions differ by more than their
// run-to-run scatter; otherwise it is *within scatter*. With one seed on
// either side the standard error is unknown and the verdict is "n/a"
// (never "within scatter": a zero scatter would call everything an error,
// an unknown one cannot excuse anything). The scatter printed beside the
// error (sd %) is the row's own sd relative to |m_ref|.
//
// The test treats the seed sd as known; with 2 seeds per row it is a rough
// estimate (the Student-t factor for 2 degrees of freedom, 4.3 instead of 2,
// would be the exact 95 % bound), so "error" means "larger than the scatter
// we measured", not a calibrated significance level.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace impactfit::bench {

// The quantities compared, in table order.
enum class Quantity : std::size_t { kFMax, kTp, kPeriod, kFRes, kHRes, kImpulse };
inline constexpr std::size_t kQuantityCount = 6;

struct QuantityInfo {
  const char* label;       // "f_max"
  const char* unit;        // "kN/m" (for the printed table)
  const char* csv_suffix;  // "kN_per_m" (column names: f_max_kN_per_m, ...)
};
const QuantityInfo& Info(Quantity q);
Quantity QuantityAt(std::size_t index);

// One run (one case, D/h0, safety factor and seed) as measured.
struct RunRecord {
  std::string case_name;  // "T01", "high", "low"
  // The preset the run used: "paper" (the grid: D and safety set), or
  // "quick" (--quick: the quick preset as it is, its own D, safety, output
  // interval and at-rest rule), which is a row of its own.
  std::string preset = "paper";
  double d_over_h0 = 0, D_m = 0, time_step_safety = 0;
  std::uint64_t seed = 0;
  double particles = 0, steps = 0, wall_s = 0, ns_per_particle_step = 0;
  std::array<std::optional<double>, kQuantityCount> values;  // nullopt: not extracted
  std::array<std::string, kQuantityCount> notes;             // why missing
  // The value is used but its extraction flagged it doubtful (the reason is
  // in runs.csv; the table only counts them).
  std::array<bool, kQuantityCount> doubtful{};
};

// What the study asked for: the reference is the finest of `d_over_h0` at
// `default_safety`, whether or not its runs exist.
struct StudyGrid {
  std::vector<std::string> cases;  // table order
  std::vector<double> d_over_h0;
  double default_safety = 0.2;
};

enum class Verdict { kReference, kWithinScatter, kError, kUnknown };
const char* ToString(Verdict v);  // "reference", "within scatter", "error", "n/a"

struct QuantityStats {
  int n = 0;  // seeds with a value
  std::optional<double> mean, sd;  // sd: nullopt with fewer than 2 values
  std::optional<double> error_rel;       // (mean - ref) / |ref|
  std::optional<double> sd_rel;          // sd / |ref|
  std::optional<double> combined_se;     // sqrt(sd^2/n + sd_ref^2/n_ref)
  Verdict verdict = Verdict::kUnknown;
  std::string note;  // why the verdict is n/a, or what went wrong
};

struct TableRow {
  std::string preset = "paper";
  double d_over_h0 = 0, D_m = 0, time_step_safety = 0;
  int seeds = 0;
  bool is_reference = false;
  double particles = 0, steps = 0, wall_s = 0, ns_per_particle_step = 0;  // seed means
  std::array<QuantityStats, kQuantityCount> q;
};

struct CaseTable {
  std::string case_name;
  // Sorted by decreasing D/h0 (coarsest first), then increasing safety.
  std::vector<TableRow> rows;
  double reference_d_over_h0 = 0, reference_safety = 0;
  bool has_reference = false;
  std::string problem;  // e.g. the reference run is missing; empty when fine
  std::vector<std::string> notes;  // per-run missing values, "D/h0 0.1 safety 0.2 seed 2: T: ..."
  std::array<int, kQuantityCount> doubtful_runs{};  // runs whose value is doubtful, per quantity
};

// Two values of D/h0 or of a safety factor are the same row when they agree
// to 1e-9 relative (they come from the same parsed option).
bool SameSetting(double a, double b);

// One table per case of grid.cases, in that order (a case with no run gets
// an empty table and a problem).
std::vector<CaseTable> BuildTables(const std::vector<RunRecord>& runs, const StudyGrid& grid);

// The table as Markdown (a row of another preset than paper is labelled
// "0.167 (quick)" in the D/h0 column): columns D/h0, D [m], safety, seeds, particles,
// steps, wall s, ns/p-s, then per quantity "err % (sd %) mark", mark one of
// "ref", "ok" (within scatter), "ERR" (error), "n/a"; an empty cell when the
// quantity is missing. Followed by the reference values, the problem and the
// notes.
std::string FormatMarkdown(const CaseTable& table);

// "0.067": a setting as it appears in file names and tables (3 decimals,
// trailing zeros dropped).
std::string SettingLabel(double x);

// A D/h0 given to three decimals (0.133, 0.067) names a simple fraction
// (2/15, 1/15): the nearest p/q with q <= 30 when it lies within 5e-4, else
// x itself. So 0.067 x h0 = 3 m is the paper preset's D = h0/15 = 0.2 m.
double SnapToFraction(double x);

}  // namespace impactfit::bench
