#include "impactfit/data/fit_result_file.h"

#include <limits>

#include "impactfit/data/coefficient_file.h"

namespace impactfit::data {

void WriteFitResultFile(const std::filesystem::path& path, const fit::FitChainResult& result,
                        const fit::CoefficientSet& fitted_set) {
  CoefficientFile file;
  file.set = fitted_set;
  file.records.resize(fit::kNumCoefficients);
  for (const fit::CoefficientEstimate& e : result.coefficients) {
    const std::size_t k = fit::Index(e.id);
    CoefficientRecord& rec = file.records[k];
    rec.name = e.name;
    rec.law = e.law;
    rec.equation = e.equation;
    rec.unit = e.unit;
    rec.published = e.published;
    rec.termination = e.termination;
    switch (e.status) {
      case fit::EstimateStatus::kFitted:
        rec.value = e.value;
        rec.fitted = true;
        rec.std_error = e.std_error;
        rec.ci95 = e.ci95;
        rec.bootstrap_ci95 = e.bootstrap_ci95;
        rec.cases = e.cases;
        break;
      case fit::EstimateStatus::kNotIdentifiable:
      case fit::EstimateStatus::kNotConverged:
        // A fit that did not converge says nothing about identifiability.
        rec.identifiable = e.status == fit::EstimateStatus::kNotConverged;
        rec.reason = e.reason;
        rec.cases = e.cases;
        file.set.values[k] = std::numeric_limits<double>::quiet_NaN();
        break;
      case fit::EstimateStatus::kNotRequested:
        rec.value = fitted_set.values[k];
        rec.fitted = false;
        break;
    }
  }
  for (const fit::LawFitResult& law : result.laws) {
    std::vector<std::string> names;
    for (const auto& c : law.coefficients) names.push_back(c.name);
    file.laws.push_back(LawRecord{law.law, static_cast<int>(law.cases_used.size()), law.dof,
                                  law.termination, law.sigma, law.whitened, std::move(names),
                                  law.correlation});
  }
  WriteCoefficientFile(path, file);
}

}  // namespace impactfit::data
