#include "impactfit/data/text_table.h"

#include <charconv>
#include <cmath>
#include <limits>

#include "impactfit/core/error.h"

namespace impactfit::data {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::string_view TrimLine(std::string_view line, bool first_line) {
  if (first_line && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);
  return Trim(line);
}

std::optional<double> ParseFiniteDouble(std::string_view token) {
  double v = 0;
  if (ParseNumber(token, &v) != NumberStatus::kOk) return std::nullopt;
  return v;
}

NumberStatus ParseNumber(std::string_view token, double* value) {
  token = Trim(token);
  if (token.empty()) return NumberStatus::kEmpty;
  if (token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return NumberStatus::kNotANumber;
  double v = 0;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ptr != token.data() + token.size()) return NumberStatus::kNotANumber;
  // from_chars reports out-of-range magnitudes (1e999) as result_out_of_range.
  if (ec == std::errc::result_out_of_range) return NumberStatus::kNotFinite;
  if (ec != std::errc()) return NumberStatus::kNotANumber;
  if (!std::isfinite(v)) return NumberStatus::kNotFinite;
  *value = v;
  return NumberStatus::kOk;
}

char DetectDelimiter(std::string_view header) {
  std::size_t counts[3] = {0, 0, 0};
  constexpr char kCandidates[3] = {',', ';', '\t'};
  bool quoted = false;
  for (const char h : header) {
    if (h == '"') quoted = !quoted;  // a doubled quote toggles twice
    if (quoted) continue;
    for (std::size_t k = 0; k < 3; ++k) counts[k] += h == kCandidates[k] ? 1 : 0;
  }
  std::size_t best_count = 0;
  char best = ',';
  for (std::size_t k = 0; k < 3; ++k)
    if (counts[k] > best_count) {
      best_count = counts[k];
      best = kCandidates[k];
    }
  return best;
}

namespace {

// The first record's text (up to the first line break outside quotes),
// after blank and comment lines, for delimiter detection.
std::string_view FirstRecord(std::string_view text) {
  std::size_t start = 0;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") start = 3;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = Trim(text.substr(start, end - start));
    if (!line.empty() && line.front() != '#') {
      bool quoted = false;
      std::size_t i = start;
      for (; i < text.size(); ++i) {
        if (text[i] == '"') {
          quoted = !quoted;
        } else if (text[i] == '\n' && !quoted) {
          break;
        }
      }
      return text.substr(start, i - start);
    }
    start = end + 1;
  }
  return {};
}

}  // namespace

std::vector<CsvRecord> TokenizeCsv(std::string_view text, const std::string& name, char delimiter,
                                   char* used) {
  if (delimiter == 0) delimiter = DetectDelimiter(FirstRecord(text));
  if (used != nullptr) *used = delimiter;
  const auto blank = [delimiter](char c) {
    return (c == ' ' || c == '\t' || c == '\r') && c != delimiter;
  };
  std::vector<CsvRecord> out;
  std::size_t i = text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
  std::size_t line = 1;
  const std::size_t n = text.size();
  while (i < n) {
    // Skip a blank or comment line.
    {
      std::size_t j = i;
      while (j < n && blank(text[j])) ++j;
      if (j == n) break;
      if (text[j] == '\n' || text[j] == '#') {
        const std::size_t end = text.find('\n', j);
        if (end == std::string_view::npos) break;
        i = end + 1;
        ++line;
        continue;
      }
    }
    CsvRecord rec;
    rec.line = line;
    bool end_of_record = false;
    while (!end_of_record) {
      while (i < n && blank(text[i])) ++i;
      std::string field;
      const std::size_t column = rec.fields.size() + 1;
      const std::size_t field_line = line;
      if (i < n && text[i] == '"') {
        ++i;
        bool closed = false;
        while (i < n) {
          const char c = text[i++];
          if (c == '"') {
            if (i < n && text[i] == '"') {
              field += '"';
              ++i;
              continue;
            }
            closed = true;
            break;
          }
          if (c == '\n') ++line;
          field += c;
        }
        if (!closed)
          throw InputError(name + ":" + std::to_string(field_line) + ": column " +
                           std::to_string(column) +
                           ": unterminated quoted field (a \" opens it and none closes it)");
        while (i < n && blank(text[i])) ++i;
        if (i < n && text[i] != delimiter && text[i] != '\n')
          throw InputError(name + ":" + std::to_string(line) + ": column " +
                           std::to_string(column) +
                           ": text after the closing quote of a quoted field; a quote inside a "
                           "quoted field is written twice (\"\")");
      } else {
        const std::size_t start = i;
        while (i < n && text[i] != delimiter && text[i] != '\n') ++i;
        std::string_view f = text.substr(start, i - start);
        while (!f.empty() && blank(f.back())) f.remove_suffix(1);
        field = std::string(f);
      }
      rec.fields.push_back(std::move(field));
      if (i >= n) {
        end_of_record = true;
      } else if (text[i] == delimiter) {
        ++i;  // at the end of the text: one more (empty) field follows
      } else {  // '\n'
        ++i;
        ++line;
        end_of_record = true;
      }
    }
    out.push_back(std::move(rec));
  }
  return out;
}

std::string CsvNumber(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general);
  return std::string(buf, r.ptr);
}

std::string CsvNumber(const std::optional<double>& v) { return v ? CsvNumber(*v) : std::string(); }

std::string CsvText(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return q + '"';
}

}  // namespace impactfit::data

#include <fstream>
#include <sstream>

#include "impactfit/core/error.h"

namespace impactfit::data {

std::string_view CsvRow::Field(std::string_view column) const {
  const auto it = columns_->find(column);
  if (it == columns_->end() || it->second >= fields_.size()) return {};
  return fields_[it->second];
}

double CsvRow::Number(std::string_view column, bool required) const {
  const std::string_view s = Field(column);
  if (s.empty()) {
    if (required) throw InputError(where_ + ": column " + std::string(column) + ": empty");
    return std::numeric_limits<double>::quiet_NaN();
  }
  const auto v = ParseFiniteDouble(s);
  if (!v)
    throw InputError(where_ + ": column " + std::string(column) + ": \"" + std::string(s) +
                     "\" is not a finite number");
  return *v;
}

void ReadCsvTable(
    const std::filesystem::path& path, const char* what, const std::vector<std::string>& required,
    const std::string& expected, const std::function<void(const CsvRow&)>& on_row,
    const std::function<void(const std::vector<std::string>&, const std::string&)>& on_header) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(file + ": cannot open " + what);
  std::ostringstream buf;
  buf << in.rdbuf();
  std::map<std::string, std::size_t, std::less<>> columns;
  bool have_header = false;
  std::size_t header_size = 0;
  for (CsvRecord& rec : TokenizeCsv(buf.str(), file, ',')) {
    auto& fields = rec.fields;
    const std::string where = file + ":" + std::to_string(rec.line);
    if (!have_header) {
      for (std::size_t i = 0; i < fields.size(); ++i) {
        if (fields[i].empty())
          throw InputError(where + ": header column " + std::to_string(i + 1) + ": empty name");
        if (!columns.emplace(fields[i], i).second)
          throw InputError(where + ": column \"" + fields[i] + "\" appears twice");
      }
      header_size = fields.size();
      if (on_header) on_header(fields, where);
      for (const auto& c : required)
        if (!columns.contains(c))
          throw InputError(where + ": missing column \"" + c + "\"" +
                           (expected.empty() ? "" : " (expected " + expected + ")"));
      have_header = true;
      continue;
    }
    if (fields.size() != header_size)
      throw InputError(where + ": " + std::to_string(fields.size()) + " cells; the header has " +
                       std::to_string(header_size) + " (" +
                       (fields.size() < header_size ? "a truncated row" : "extra cells") + ")");
    on_row(CsvRow(&columns, std::move(fields), where));
  }
  if (!have_header) throw InputError(file + ": empty " + what + " (no header row)");
}

}  // namespace impactfit::data
