// Small text-table helpers shared by every CSV reader in data/: the one
// RFC 4180 tokenizer, trimming, and strict number parsing with
// std::from_chars.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace impactfit::data {

// Strips a UTF-8 BOM, a trailing CR and surrounding blanks.
std::string_view TrimLine(std::string_view line, bool first_line);
std::string_view Trim(std::string_view s);
// The whole token must be a finite number.
std::optional<double> ParseFiniteDouble(std::string_view token);

// Like ParseFiniteDouble, but says why a token is refused.
enum class NumberStatus { kOk, kEmpty, kNotANumber, kNotFinite };
NumberStatus ParseNumber(std::string_view token, double* value);

// The most frequent of ',', ';' and '\t' in a header line, outside double
// quotes (',' when none occurs; ties go to the earlier in that list).
char DetectDelimiter(std::string_view header);

// One record of a CSV text: its fields (unquoted) and the line it starts on.
struct CsvRecord {
  std::size_t line = 0;
  std::vector<std::string> fields;
};

// Splits CSV text into records (RFC 4180). Fields are separated by
// `delimiter` (0: detected from the first record with DetectDelimiter); a
// field wrapped in double quotes may hold the delimiter, line breaks (LF or
// CRLF, kept as written) and doubled quotes ("" reads as "). Records end at
// LF or CRLF. Blanks around a field (and around its quotes) are dropped;
// text inside quotes is kept as it is. A UTF-8 BOM is skipped; blank lines
// and lines whose first character is '#' are skipped. An unterminated
// quote, or text between a closing quote and the next delimiter, is an
// InputError "name:line: column N: ...". `*used` receives the delimiter.
std::vector<CsvRecord> TokenizeCsv(std::string_view text, const std::string& name,
                                   char delimiter = 0, char* used = nullptr);

// Writing CSV fields: the shortest text that reads back as the same double;
// empty for an absent optional; text quoted when it holds a comma, a quote
// or a line break (line breaks become blanks).
std::string CsvNumber(double v);
std::string CsvNumber(const std::optional<double>& v);
std::string CsvText(const std::string& s);

}  // namespace impactfit::data

#include <filesystem>
#include <functional>
#include <map>

namespace impactfit::data {

// One comma-separated row of a simple table (campaigns, feature tables), with
// its columns looked up by header name.
class CsvRow {
 public:
  CsvRow(const std::map<std::string, std::size_t, std::less<>>* columns,
         std::vector<std::string> fields, std::string where)
      : columns_(columns), fields_(std::move(fields)), where_(std::move(where)) {}
  // The field of `column`, empty when the column is absent or the row short.
  std::string_view Field(std::string_view column) const;
  // The field as a finite number; NaN when empty and not required. Throws
  // InputError "file:line: column NAME: "tok" is not a finite number".
  double Number(std::string_view column, bool required = true) const;
  const std::string& where() const { return where_; }  // "file:line"

 private:
  const std::map<std::string, std::size_t, std::less<>>* columns_;
  std::vector<std::string> fields_;
  std::string where_;
};

// Reads a comma-separated table with a header row (TokenizeCsv: quoted
// fields, CRLF, a UTF-8 BOM; blank lines and '#' comment lines skipped). Every `required` column must be in
// the header (else InputError naming the file, line, column and `expected`);
// a header naming a column twice, and a row with fewer or more cells than the
// header, are refused (InputError naming the file and line).
// Calls `on_row` for each data row. `what` names the table in messages
// ("campaign file"). Throws InputError for an unreadable or empty file.
// `on_header`, when given, is called once with the header's column names and
// "file:line" (to refuse a table of the wrong kind).
void ReadCsvTable(
    const std::filesystem::path& path, const char* what, const std::vector<std::string>& required,
    const std::string& expected, const std::function<void(const CsvRow&)>& on_row,
    const std::function<void(const std::vector<std::string>&, const std::string&)>& on_header = {});

}  // namespace impactfit::data
