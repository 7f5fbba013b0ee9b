// Measured force-time records (flume or field load cells) as CSV: the
// ingestion reader behind `impactfit ingest`.
//
// Accepted layout: one header row, then one sample per row. The delimiter is
// detected from the header (',', ';' or tab, whichever occurs most); a UTF-8
// BOM, CRLF line ends, blank lines and lines starting with '#' are ignored;
// fields may be quoted as in RFC 4180 (delimiters, line breaks and doubled
// quotes inside the quotes); in ';'- or tab-separated files a decimal comma
// (1,25) is read as a decimal point.
//
// Columns are chosen by name, case-insensitively, either the whole header
// ("force_kN") or its name without the unit ("force"). A header carries its
// unit as a suffix (t_ms, force_kN, force_N_per_m) or in brackets
// ("Force [kN]", "time (ms)", "t [us]"; "t_s [s]" names it twice, which is
// the same). When no column is named, the time column is guessed among
// t / time and the force column among f / force / load / fx; the optional
// channels only from unambiguous names (contact_height, flow_depth,
// velocity ...). Units given in the options override nothing:
// an option that contradicts the header's unit is an error.
//
// Units are converted once, here: time (s, ms, us) to s; force to kN/m, a
// total force (N, kN) being divided by the channel width. Several force columns (load
// cells) are converted one by one and summed into force_kN_per_m; with
// keep_load_cells each is also stored as load_cell_<name> (kN/m). Every
// channel remembers its unit in the file (Channel::source_unit).
//
// Errors are InputError with one line naming the file, the line and the
// column (number and header) and what was expected.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "impactfit/data/dataset.h"
#include "impactfit/core/error.h"

namespace impactfit::data {

struct MeasurementCsvOptions {
  std::string time_column;                 // empty: guess
  std::vector<std::string> force_columns;  // empty: guess one; several: load cells
  bool keep_load_cells = false;            // store each cell beside the sum
  std::string height_column;               // contact height on the wall, m (default unit)
  std::string depth_column;                // flow depth, m (default unit)
  std::string velocity_column;             // flow velocity, m/s
  std::string time_unit;                   // "s" | "ms" | "us"; empty: from the header
  std::string force_unit;                  // "N" | "kN" | "N/m" | "kN/m"; empty: from the header
  std::optional<double> width_m;           // channel width; required for total forces

  // "field = value; must be ..." for each bad option (units, width).
  Violations Validate() const;
};

struct MeasurementTable {
  TimeSeries series;       // t_s [s], force_kN_per_m [kN/m], optional channels
  ProvenanceStep reading;  // step "read_csv": file, columns, units, width, rows
};

// Reads a file. Throws InputError (one line: file, line, column, expectation).
MeasurementTable ReadMeasurementCsv(const std::filesystem::path& path,
                                    const MeasurementCsvOptions& options);
// The same on text already in memory; `name` stands for the file in messages.
MeasurementTable ParseMeasurementCsv(std::string_view text, const std::string& name,
                                     const MeasurementCsvOptions& options);

}  // namespace impactfit::data
