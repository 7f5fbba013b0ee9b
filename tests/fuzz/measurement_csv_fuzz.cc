// libFuzzer target for the measurement CSV reader (tests/fuzz/run.sh).
// Any input must either parse into a valid series or raise InputError; any
// other exception, a crash or a sanitizer report is a bug. Crash inputs are
// kept in tests/fuzz/regressions/ and replayed by measurement_csv_replay_test.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "impactfit/core/error.h"
#include "impactfit/data/measurement_csv.h"

namespace {

using impactfit::data::MeasurementCsvOptions;

// A few option sets so that unit, width and load-cell paths are reached.
const MeasurementCsvOptions* Options(std::size_t i) {
  static const MeasurementCsvOptions kSets[] = {
      [] { return MeasurementCsvOptions{}; }(),
      [] {
        MeasurementCsvOptions o;
        o.width_m = 0.2;
        o.time_unit = "ms";
        o.force_unit = "N";
        return o;
      }(),
      [] {
        MeasurementCsvOptions o;
        o.width_m = 1e-3;
        o.force_columns = {"a", "b"};
        o.keep_load_cells = true;
        o.height_column = "h";
        return o;
      }(),
  };
  return i < std::size(kSets) ? &kSets[i] : nullptr;
}

void CheckInvariants(const impactfit::data::MeasurementTable& m) {
  const auto& t = m.series.t_s;
  if (t.empty()) std::abort();
  for (std::size_t i = 0; i < t.size(); ++i)
    if (!std::isfinite(t[i]) || (i > 0 && !(t[i] > t[i - 1]))) std::abort();
  const auto* f = m.series.Find(impactfit::data::kForceChannel);
  if (f == nullptr || f->values.size() != t.size()) std::abort();
  for (const auto& c : m.series.channels) {
    if (c.values.size() != t.size() * c.components) std::abort();
    for (const double v : c.values)
      if (!std::isfinite(v)) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (std::size_t i = 0; const MeasurementCsvOptions* o = Options(i); ++i) {
    try {
      CheckInvariants(impactfit::data::ParseMeasurementCsv(text, "fuzz.csv", *o));
    } catch (const impactfit::InputError&) {
      // Rejected with a message: the expected outcome for bad input.
    }
  }
  return 0;
}
