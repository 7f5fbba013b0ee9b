#include "impactfit/data/measurement_csv.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>

#include "impactfit/core/error.h"
#include "impactfit/data/text_table.h"

namespace impactfit::data {
namespace {

enum class Quantity { kTime, kForce, kLength, kVelocity };

struct UnitInfo {
  const char* canonical;
  double factor;       // to s, kN (total) or kN/m, m, m/s
  bool total = false;  // a total force, to be divided by the width
};

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

std::string Num(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

// Units accepted per quantity, compared case-insensitively, "_per_" read as "/".
std::optional<UnitInfo> LookupUnit(Quantity q, std::string_view unit) {
  std::string u = Lower(unit);
  for (std::size_t pos; (pos = u.find("_per_")) != std::string::npos;) u.replace(pos, 5, "/");
  switch (q) {
    case Quantity::kTime:
      if (u == "s") return UnitInfo{"s", 1.0};
      if (u == "ms") return UnitInfo{"ms", 1e-3};
      if (u == "us" || u == "\xC2\xB5s" || u == "\xCE\xBCs") return UnitInfo{"us", 1e-6};
      break;
    case Quantity::kForce:
      if (u == "n") return UnitInfo{"N", 1e-3, true};
      if (u == "kn") return UnitInfo{"kN", 1.0, true};
      if (u == "n/m") return UnitInfo{"N/m", 1e-3};
      if (u == "kn/m") return UnitInfo{"kN/m", 1.0};
      break;
    case Quantity::kLength:
      if (u == "m") return UnitInfo{"m", 1.0};
      if (u == "cm") return UnitInfo{"cm", 1e-2};
      if (u == "mm") return UnitInfo{"mm", 1e-3};
      break;
    case Quantity::kVelocity:
      if (u == "m/s") return UnitInfo{"m/s", 1.0};
      break;
  }
  return std::nullopt;
}

const char* Accepted(Quantity q) {
  switch (q) {
    case Quantity::kTime:
      return "s, ms, us (\xC2\xB5s)";
    case Quantity::kForce:
      return "N, kN, N/m, kN/m";
    case Quantity::kLength:
      return "m, cm, mm";
    case Quantity::kVelocity:
      return "m/s";
  }
  return "";
}

const char* QuantityName(Quantity q) {
  switch (q) {
    case Quantity::kTime:
      return "time";
    case Quantity::kForce:
      return "force";
    case Quantity::kLength:
      return "length";
    case Quantity::kVelocity:
      return "velocity";
  }
  return "";
}

// A header split into its name and the unit it carries (as written).
struct Header {
  std::string raw;
  std::string base;  // lower case, without the unit
  std::string unit;
};

// Unit suffixes, longest first, so "_kn_per_m" wins over "_m" and "_m_per_s"
// over "_s" (lower case; "\xC2\xB5s" is the micro sign, "\xCE\xBCs" the Greek mu).
constexpr std::array<std::string_view, 16> kSuffixes = {
    "_kn_per_m", "_m_per_s", "_n_per_m", "_kn/m", "_n/m", "_m/s", "_\xC2\xB5s", "_\xCE\xBCs",
    "_kn",       "_ms",      "_us",      "_mm",   "_cm",  "_n",   "_s",         "_m"};

// Splits a unit suffix off `raw` ("force_kN" -> "force", "kN").
bool SplitSuffix(std::string_view raw, std::string_view* base, std::string* unit) {
  const std::string lower = Lower(raw);
  for (const std::string_view s : kSuffixes) {
    if (lower.size() > s.size() && std::string_view(lower).ends_with(s)) {
      *unit = std::string(raw.substr(raw.size() - s.size() + 1));
      *base = raw.substr(0, raw.size() - s.size());
      return true;
    }
  }
  return false;
}

std::string NormalizedUnit(std::string_view unit) {
  std::string u = Lower(unit);
  for (std::size_t pos; (pos = u.find("_per_")) != std::string::npos;) u.replace(pos, 5, "/");
  return u;
}

Header ParseHeader(std::string_view field) {
  Header h;
  h.raw = std::string(Trim(field));
  std::string_view raw = h.raw;
  std::string_view base = raw;
  if (!raw.empty() && (raw.back() == ']' || raw.back() == ')')) {
    const char open = raw.back() == ']' ? '[' : '(';
    const std::size_t pos = raw.rfind(open);
    if (pos != std::string_view::npos) {
      h.unit = std::string(Trim(raw.substr(pos + 1, raw.size() - pos - 2)));
      base = raw.substr(0, pos);
      while (!base.empty() && (base.back() == ' ' || base.back() == '_')) base.remove_suffix(1);
      // "t_s [s]", "force_kN_per_m [kN/m]": a suffix that repeats the
      // bracketed unit is part of the unit, not of the name.
      std::string_view stem;
      std::string suffix_unit;
      if (SplitSuffix(base, &stem, &suffix_unit) &&
          NormalizedUnit(suffix_unit) == NormalizedUnit(h.unit))
        base = stem;
    }
  } else {
    std::string_view stem;
    if (SplitSuffix(raw, &stem, &h.unit)) base = stem;
  }
  h.base = Lower(Trim(base));
  return h;
}

std::string Describe(const std::vector<Header>& headers, std::size_t i) {
  return "column " + std::to_string(i + 1) + " (" +
         (headers[i].raw.empty() ? "unnamed" : headers[i].raw) + ")";
}

std::string Available(const std::vector<Header>& headers) {
  std::string out;
  for (const Header& h : headers)
    out += (out.empty() ? "" : ", ") + (h.raw.empty() ? "(unnamed)" : h.raw);
  return out;
}

struct Selected {
  std::size_t index = 0;
  Quantity quantity = Quantity::kTime;
  UnitInfo unit{"", 1.0};
  std::string channel;         // destination channel name ("" for time)
  std::vector<double> values;  // source units
};

class Reader {
 public:
  Reader(std::string_view text, const std::string& name, const MeasurementCsvOptions& options)
      : text_(text), file_(name), options_(options) {}

  MeasurementTable Run();

 private:
  [[noreturn]] void Fail(std::size_t line, const std::string& what) const {
    throw InputError(file_ + ":" + std::to_string(line) + ": " + what);
  }
  std::size_t FindColumn(const std::string& requested, const char* option) const;
  std::optional<std::size_t> Guess(const std::vector<std::string_view>& names, const char* what,
                                   const char* option) const;
  UnitInfo ResolveUnit(std::size_t column, Quantity q, const std::string& option_unit,
                       const char* option) const;

  std::string_view text_;
  std::string file_;
  const MeasurementCsvOptions& options_;
  std::vector<Header> headers_;
  std::size_t header_line_ = 0;
};

std::size_t Reader::FindColumn(const std::string& requested, const char* option) const {
  const std::string want = Lower(requested);
  const Header want_h = ParseHeader(requested);
  std::vector<std::size_t> hits;
  for (std::size_t i = 0; i < headers_.size(); ++i)
    if (Lower(headers_[i].raw) == want) hits.push_back(i);
  if (hits.empty())
    for (std::size_t i = 0; i < headers_.size(); ++i)
      if (headers_[i].base == want ||
          (!want_h.unit.empty() && headers_[i].base == want_h.base &&
           NormalizedUnit(headers_[i].unit) == NormalizedUnit(want_h.unit)))
        hits.push_back(i);
  if (hits.empty())
    Fail(header_line_, std::string("no column \"") + requested + "\" (" + option +
                           "); available columns: " + Available(headers_));
  if (hits.size() > 1)
    Fail(header_line_, std::string("column name \"") + requested + "\" (" + option +
                           ") is ambiguous: " + Describe(headers_, hits[0]) + " and " +
                           Describe(headers_, hits[1]));
  return hits[0];
}

std::optional<std::size_t> Reader::Guess(const std::vector<std::string_view>& names,
                                         const char* what, const char* option) const {
  std::vector<std::size_t> hits;
  for (std::size_t i = 0; i < headers_.size(); ++i)
    for (const std::string_view n : names)
      if (headers_[i].base == n || Lower(headers_[i].raw) == n) {
        hits.push_back(i);
        break;
      }
  if (hits.size() > 1)
    Fail(header_line_, std::string("several columns could be the ") + what + ": " +
                           Describe(headers_, hits[0]) + " and " + Describe(headers_, hits[1]) +
                           "; choose one with " + option);
  if (hits.empty()) return std::nullopt;
  return hits[0];
}

UnitInfo Reader::ResolveUnit(std::size_t column, Quantity q, const std::string& option_unit,
                             const char* option) const {
  const Header& h = headers_[column];
  std::optional<UnitInfo> from_option;
  if (!option_unit.empty()) {
    from_option = LookupUnit(q, option_unit);
    if (!from_option)  // Validate() normally catches this first
      throw InputError(std::string(option) + " = " + option_unit +
                       ": unknown unit; must be one of " + Accepted(q));
  }
  if (!h.unit.empty()) {
    const auto from_file = LookupUnit(q, h.unit);
    if (!from_file)
      Fail(header_line_, Describe(headers_, column) + ": unknown " + QuantityName(q) + " unit \"" +
                             h.unit + "\"; must be one of " + Accepted(q));
    if (from_option && std::string_view(from_option->canonical) != from_file->canonical)
      Fail(header_line_, Describe(headers_, column) + " is in " + from_file->canonical + " but " +
                             option + " = " + option_unit);
    return *from_file;
  }
  if (from_option) return *from_option;
  switch (q) {
    case Quantity::kLength:
      return UnitInfo{"m", 1.0};
    case Quantity::kVelocity:
      return UnitInfo{"m/s", 1.0};
    default:
      Fail(header_line_, Describe(headers_, column) + ": no " + QuantityName(q) +
                             " unit; put it in the header (" +
                             (q == Quantity::kTime ? "t_s, t_ms, t_us, \"time [ms]\""
                                                   : "force_kN, force_N_per_m, \"force [kN]\"") +
                             ") or pass " + option + " (" + Accepted(q) + ")");
  }
}

std::string Sanitize(std::string_view s) {
  std::string out;
  for (const char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    out += ok ? c : '_';
  }
  return out.empty() ? std::string("unnamed") : out;
}

MeasurementTable Reader::Run() {
  {
    const Violations bad = options_.Validate();
    if (!bad.empty()) throw InputError(bad.Joined());
  }
  // Records (RFC 4180), with their line numbers; blank and comment lines skipped.
  char delimiter = ',';
  const std::vector<CsvRecord> rows = TokenizeCsv(text_, file_, 0, &delimiter);
  if (rows.empty()) throw InputError(file_ + ": empty file (no header row)");
  header_line_ = rows.front().line;
  for (const std::string& f : rows.front().fields) headers_.push_back(ParseHeader(f));
  if (rows.size() == 1)
    throw InputError(file_ + ": no data rows after the header (line " +
                     std::to_string(header_line_) + ")");

  // Choose the columns.
  std::vector<Selected> cols;
  {
    std::size_t t = 0;
    if (!options_.time_column.empty()) {
      t = FindColumn(options_.time_column, "--time-col");
    } else if (const auto g = Guess({"t", "time"}, "time", "--time-col")) {
      t = *g;
    } else {
      Fail(header_line_,
           "no time column (looked for t, time, t_s, t_ms, \"time [s]\"); available "
           "columns: " +
               Available(headers_) + "; name it with --time-col");
    }
    cols.push_back({t,
                    Quantity::kTime,
                    ResolveUnit(t, Quantity::kTime, options_.time_unit, "--time-unit"),
                    "",
                    {}});
  }
  std::vector<std::size_t> force_idx;
  if (!options_.force_columns.empty()) {
    for (const std::string& name : options_.force_columns)
      force_idx.push_back(FindColumn(name, "--force-col"));
  } else if (const auto g =
                 Guess({"f", "force", "load", "fx", "f_x", "force_x", "total_force", "force_total"},
                       "force", "--force-col")) {
    force_idx.push_back(*g);
  } else {
    Fail(header_line_,
         "no force column (looked for F, force, load, Fx, force_kN, \"force [N]\"); "
         "available columns: " +
             Available(headers_) + "; name it with --force-col");
  }
  for (const std::size_t i : force_idx) {
    const UnitInfo u = ResolveUnit(i, Quantity::kForce, options_.force_unit, "--force-unit");
    if (u.total && !options_.width_m)
      Fail(header_line_, Describe(headers_, i) + " is a total force in " + u.canonical +
                             ": --width (channel width, m) is required to give kN/m");
    cols.push_back({i, Quantity::kForce, u, "load_cell_" + Sanitize(headers_[i].raw), {}});
  }
  struct Optional {
    const std::string& option_value;
    const char* option;
    std::vector<std::string_view> guesses;
    Quantity q;
    const char* channel;
  };
  const Optional optional[] = {{options_.height_column,
                                "--height-col",
                                {"contact_height", "h_contact", "h_wall", "wall_height"},
                                Quantity::kLength,
                                kContactHeightChannel},
                               {options_.depth_column,
                                "--depth-col",
                                {"flow_depth", "depth"},
                                Quantity::kLength,
                                "flow_depth_m"},
                               {options_.velocity_column,
                                "--velocity-col",
                                {"velocity", "flow_velocity"},
                                Quantity::kVelocity,
                                "velocity_m_per_s"}};
  for (const Optional& o : optional) {
    std::optional<std::size_t> i;
    if (!o.option_value.empty())
      i = FindColumn(o.option_value, o.option);
    else
      i = Guess(o.guesses, o.channel, o.option);
    if (i) cols.push_back({*i, o.q, ResolveUnit(*i, o.q, "", o.option), o.channel, {}});
  }
  const auto role = [](const Selected& c) {
    if (c.quantity == Quantity::kTime) return std::string("time");
    if (c.quantity == Quantity::kForce) return std::string("force");
    return c.channel;
  };
  for (std::size_t a = 0; a < cols.size(); ++a)
    for (std::size_t b = a + 1; b < cols.size(); ++b)
      if (cols[a].index == cols[b].index)
        Fail(header_line_, Describe(headers_, cols[a].index) + " is chosen twice (as " +
                               role(cols[a]) + " and as " + role(cols[b]) + ")");

  // Read the samples.
  const bool decimal_comma = delimiter != ',';
  std::string scratch;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const std::size_t line_no = rows[r].line;
    std::vector<std::string_view> fields(rows[r].fields.begin(), rows[r].fields.end());
    while (fields.size() > headers_.size() && fields.back().empty()) fields.pop_back();
    if (fields.size() != headers_.size())
      Fail(line_no, std::to_string(fields.size()) + " fields; the header (line " +
                        std::to_string(header_line_) + ") has " + std::to_string(headers_.size()));
    for (Selected& c : cols) {
      std::string_view token = fields[c.index];
      if (decimal_comma && token.find(',') != std::string_view::npos &&
          token.find('.') == std::string_view::npos) {
        scratch.assign(token);
        std::replace(scratch.begin(), scratch.end(), ',', '.');
        token = scratch;
      }
      double v = 0;
      const std::string where = Describe(headers_, c.index) + ": ";
      switch (ParseNumber(token, &v)) {
        case NumberStatus::kOk:
          break;
        case NumberStatus::kEmpty:
          Fail(line_no, where + "empty cell; expected a number");
        case NumberStatus::kNotANumber:
          Fail(line_no, where + "\"" + std::string(fields[c.index]) + "\" is not a number");
        case NumberStatus::kNotFinite:
          Fail(line_no, where + "\"" + std::string(fields[c.index]) +
                            "\" is NaN or infinite; every value must be finite");
      }
      if (c.quantity == Quantity::kTime && !c.values.empty() && !(v > c.values.back()))
        Fail(line_no, where + "time " + Num(v) + " " + c.unit.canonical +
                          " is not after the previous sample's " + Num(c.values.back()) + " " +
                          c.unit.canonical + "; time must be strictly increasing");
      c.values.push_back(v);
    }
  }

  // Convert once.
  MeasurementTable out;
  const double width = options_.width_m.value_or(1.0);
  TimeSeries& s = out.series;
  s.t_s = cols[0].values;
  for (double& t : s.t_s) t *= cols[0].unit.factor;
  for (std::size_t i = 1; i < s.t_s.size(); ++i)
    if (!(s.t_s[i] > s.t_s[i - 1]))  // only possible through underflow of tiny steps
      Fail(rows[i + 1].line, Describe(headers_, cols[0].index) +
                                  ": time step below the resolution of a double after conversion");
  Channel total{kForceChannel, "kN/m", 1, std::vector<double>(s.t_s.size(), 0.0), ""};
  std::vector<Channel> cells, others;
  std::string force_names, force_units;
  for (std::size_t k = 1; k < cols.size(); ++k) {
    Selected& c = cols[k];
    const double factor = c.unit.factor / (c.unit.total ? width : 1.0);
    for (std::size_t i = 0; i < c.values.size(); ++i) {
      const double source = c.values[i];
      c.values[i] *= factor;
      if (!std::isfinite(c.values[i]))  // e.g. 1e308 N over a 1 mm width
        Fail(rows[i + 1].line, Describe(headers_, c.index) + ": " + Num(source) + " " +
                                    c.unit.canonical + " overflows after conversion");
    }
    if (c.quantity == Quantity::kForce) {
      for (std::size_t i = 0; i < c.values.size(); ++i) {
        total.values[i] += c.values[i];
        if (!std::isfinite(total.values[i]))
          Fail(rows[i + 1].line, "the sum of the force columns overflows");
      }
      total.source_unit += (total.source_unit.empty() ? "" : ",") + std::string(c.unit.canonical);
      force_names += (force_names.empty() ? "" : ",") + headers_[c.index].raw;
      cells.push_back({c.channel, "kN/m", 1, std::move(c.values), c.unit.canonical});
    } else {
      others.push_back({c.channel, c.quantity == Quantity::kVelocity ? "m/s" : "m", 1,
                        std::move(c.values), c.unit.canonical});
    }
  }
  // One unit for the sum when all cells agree.
  bool same = true;
  for (const Channel& c : cells) same = same && c.source_unit == cells.front().source_unit;
  if (same) total.source_unit = cells.front().source_unit;
  force_units = total.source_unit;
  s.channels.push_back(std::move(total));
  if (options_.keep_load_cells && cells.size() > 1)
    for (Channel& c : cells) s.channels.push_back(std::move(c));
  for (Channel& c : others) s.channels.push_back(std::move(c));

  out.reading.step = "read_csv";
  ConfigMap& p = out.reading.parameters;
  p["file"] = file_;
  p["delimiter"] = std::string(delimiter == ',' ? "comma" : delimiter == ';' ? "semicolon" : "tab");
  p["rows"] = static_cast<std::int64_t>(s.t_s.size());
  p["time_column"] = headers_[cols[0].index].raw;
  p["time_unit"] = std::string(cols[0].unit.canonical);
  p["force_columns"] = force_names;
  p["force_units"] = force_units;
  p["load_cells"] = std::string(
      cells.size() > 1 ? (options_.keep_load_cells ? "summed_and_kept" : "summed") : "single");
  if (options_.width_m) p["width_m"] = *options_.width_m;
  for (std::size_t k = 1; k < cols.size(); ++k)
    if (cols[k].quantity != Quantity::kForce) {
      p[cols[k].channel + "_column"] = headers_[cols[k].index].raw;
      p[cols[k].channel + "_unit"] = std::string(cols[k].unit.canonical);
    }
  return out;
}

}  // namespace

Violations MeasurementCsvOptions::Validate() const {
  Violations v;
  if (!time_unit.empty() && !LookupUnit(Quantity::kTime, time_unit))
    v.Add("--time-unit = " + time_unit + ": unknown unit; must be one of " +
                Accepted(Quantity::kTime));
  if (!force_unit.empty() && !LookupUnit(Quantity::kForce, force_unit))
    v.Add("--force-unit = " + force_unit + ": unknown unit; must be one of " +
                Accepted(Quantity::kForce));
  if (width_m && !(std::isfinite(*width_m) && *width_m > 0.0))
    v.Add("--width = " + Num(*width_m) + "; must be a finite number > 0 (channel width, m)");
  for (const std::string& c : force_columns)
    if (c.empty()) v.Add("--force-col = \"\"; must name a column");
  return v;
}

MeasurementTable ParseMeasurementCsv(std::string_view text, const std::string& name,
                                     const MeasurementCsvOptions& options) {
  return Reader(text, name, options).Run();
}

MeasurementTable ReadMeasurementCsv(const std::filesystem::path& path,
                                    const MeasurementCsvOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open measurement file");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw InputError(path.string() + ": read error");
  return ParseMeasurementCsv(buf.str(), path.string(), options);
}

}  // namespace impactfit::data
