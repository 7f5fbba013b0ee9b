#include "impactfit/data/text_table.h"

#include <charconv>
#include <limits>
#include <cmath>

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

std::vector<std::string_view> SplitFields(std::string_view line, char delimiter) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t pos = line.find(delimiter, start);
    out.push_back(Trim(line.substr(start, pos == std::string_view::npos ? pos : pos - start)));
    if (pos == std::string_view::npos) break;
    start = pos + 1;
  }
  return out;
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
  std::size_t best_count = 0;
  char best = ',';
  for (const char c : {',', ';', '\t'}) {
    std::size_t n = 0;
    for (const char h : header) n += h == c ? 1 : 0;
    if (n > best_count) {
      best_count = n;
      best = c;
    }
  }
  return best;
}

std::string_view Unquote(std::string_view field) {
  if (field.size() >= 2 && field.front() == '"' && field.back() == '"')
    return Trim(field.substr(1, field.size() - 2));
  return field;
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
  std::ifstream in(path);
  if (!in) throw InputError(file + ": cannot open " + what);
  std::map<std::string, std::size_t, std::less<>> columns;
  std::string raw;
  std::size_t line_no = 0;
  bool have_header = false;
  std::size_t header_size = 0;
  while (std::getline(in, raw)) {
    ++line_no;
    const std::string_view line = TrimLine(raw, line_no == 1);
    if (line.empty() || line.front() == '#') continue;
    auto fields = SplitFields(line, ',');
    const std::string where = file + ":" + std::to_string(line_no);
    if (!have_header) {
      for (std::size_t i = 0; i < fields.size(); ++i) {
        if (fields[i].empty())
          throw InputError(where + ": header column " + std::to_string(i + 1) + ": empty name");
        if (!columns.emplace(std::string(fields[i]), i).second)
          throw InputError(where + ": column \"" + std::string(fields[i]) + "\" appears twice");
      }
      header_size = fields.size();
      if (on_header) {
        std::vector<std::string> names;
        for (const auto f : fields) names.emplace_back(f);
        on_header(names, where);
      }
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
