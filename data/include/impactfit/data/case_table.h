// Tables of impact cases for `impactfit predict --batch`, and the table of
// predictions it writes.
//
// Case table (CSV, header row, columns in any order, the campaign-file
// names): h0_m, alpha0_deg, n0, u0_m_per_s (required); id, L_m, D_m
// (optional; an empty L_m or D_m cell is a missing value); group and tag are
// accepted and ignored, so a campaign file (data/campaigns/paper80.csv) is a
// case table as it stands. Any other column is refused (a misspelt L_m would
// otherwise drop the L/h0 check without a word). A UTF-8 BOM, CRLF, blank and
// '#' lines are skipped; a row with fewer or more cells than the header and a
// column named twice are refused (text_table.h).
//
// Prediction table: one row per case, in the case table's order; the columns
// are listed by PredictionTableColumns and documented in README.md
// ("impactfit predict", --batch). Numbers are the shortest text that reads
// back as the same double; an empty cell is a value the case does not have.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "impactfit/fit/prediction.h"

namespace impactfit::data {

struct CaseTableRow {
  std::string where;  // "file:line", or "file:line (id C22)" with an id
  std::string id;     // empty without an id column
  double h0_m = 0, alpha0_deg = 0, n0 = 0, u0_m_per_s = 0;
  std::optional<double> L_m, D_m;
};

// Reads a case table. Cells that are not numbers (or empty required ones)
// are collected over the whole table and thrown as one InputError, one line
// per problem naming the row, the column and the accepted range (at most 20
// lines, then how many more). Ranges themselves are checked by the caller
// (ImpactCase::Validate); the messages only state them. An empty table (a
// header and no row) is refused.
std::vector<CaseTableRow> ReadCaseTable(const std::filesystem::path& path);

// The column names of the prediction table; the band's columns only when
// `with_band`.
std::vector<std::string> PredictionTableColumns(bool with_band);

// Writes the table to `path` ("-": standard output) through AtomicTextFile.
// `cases` and `predictions` are parallel (one prediction per case row).
// `with_band`: the band columns are written (empty for undefined cases).
void WritePredictionTable(const std::filesystem::path& path, const std::vector<CaseTableRow>& cases,
                          const std::vector<fit::CasePrediction>& predictions, bool with_band);

}  // namespace impactfit::data
