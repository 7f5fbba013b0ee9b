#include "impactfit/data/cross_validation_csv.h"

#include "impactfit/data/atomic_file.h"
#include "impactfit/data/text_table.h"

namespace impactfit::data {
namespace {

std::optional<double> Metric(const std::optional<fit::CurveComparison>& c, int which) {
  if (!c) return std::nullopt;
  switch (which) {
    case 0: return c->nrmse;
    case 1: return c->peak_error;
    case 2: return c->impulse_error;
    default: return c->residual_error;
  }
}

}  // namespace

void WriteCrossValidationCsv(const std::filesystem::path& path,
                             const fit::CrossValidationResult& result) {
  AtomicTextFile file(path);
  auto& out = file.stream();
  out << kCrossValidationHeader << '\n';
  for (const auto& f : result.folds) {
    out << CsvText(f.id);
    for (int m = 0; m < 4; ++m)
      out << ',' << CsvNumber(Metric(f.published, m)) << ',' << CsvNumber(Metric(f.refitted, m));
    const auto& any = f.published ? f.published : f.refitted;
    out << ',' << CsvNumber(any ? std::optional(any->measured_peak_kN_per_m) : std::nullopt) << ','
        << CsvNumber(any ? std::optional(any->measured_impulse_kNs_per_m) : std::nullopt) << ','
        << CsvText(f.note) << '\n';
  }
  file.Commit();
}

}  // namespace impactfit::data
