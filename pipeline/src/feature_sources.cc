#include "impactfit/pipeline/feature_sources.h"

#include <algorithm>
#include <iostream>
#include <map>

#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/dataset.h"
#include "impactfit/data/features_csv.h"
#include "impactfit/fit/extract_case.h"
#include "impactfit/pipeline/run_record.h"

namespace impactfit::pipeline {
namespace fs = std::filesystem;

std::vector<fs::path> ExpandInputs(const std::vector<std::string>& inputs) {
  std::vector<fs::path> files;
  for (const auto& in : inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      std::vector<fs::path> found;
      for (const auto& e : fs::directory_iterator(in, ec)) {
        const auto ext = e.path().extension();
        const std::string name = e.path().filename().string();
        if (e.is_regular_file() && (ext == ".h5" || ext == ".csv") && name.front() != '.' &&
            name != "index.csv")
          found.push_back(e.path());
      }
      if (found.empty())
        throw InputError(in + ": folder holds no .h5 dataset or .csv feature table");
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(in, ec)) {
      files.emplace_back(in);
    } else {
      throw InputError(in + ": no such file or folder");
    }
  }
  if (files.empty()) throw InputError("no input files given");
  return files;
}

fit::CaseFeatures ExtractDatasetFeatures(const fs::path& h5, const ExtractionSettings& settings) {
  const data::Dataset ds = data::ReadDataset(h5);
  if (settings.refuse_blow_up && ReadRunRecord(ds).BlewUp())
    throw InputError(h5.string() + ": the run blew up; its record is not used");
  const fit::ImpactRecord rec = ImpactRecordOf(ds, h5, settings.default_u_m_m_per_s);
  try {
    fit::FeatureExtractionOptions options;
    options.contact_height_shape = settings.contact_height_shape;
    fit::CaseFeatures f = fit::ExtractCaseFeatures(rec, options, {}, settings.law_start);
    f.u_m_m_per_s = rec.u_m_m_per_s;
    return f;
  } catch (const InputError& e) {
    throw InputError(h5.string() + ": " + e.what());
  }
}

std::vector<fit::CaseFeatures> LoadFeatures(const std::vector<fs::path>& files,
                                            const ExtractionSettings& settings) {
  // Each file once, each feature-table case once: a case counted twice would
  // shrink every standard error.
  for (std::size_t i = 0; i < files.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (data::SameFile(files[i], files[j]))
        throw InputError(files[i].string() + ": given twice (also as " + files[j].string() +
                         "); each input may appear once");
  std::vector<fit::CaseFeatures> all;
  std::map<std::string, std::string> table_of_id;
  for (const auto& f : files) {
    if (f.extension() == ".csv") {
      auto rows = data::ReadFeaturesCsv(f);
      for (const auto& r : rows)
        if (const auto [it, fresh] = table_of_id.emplace(r.id, f.string()); !fresh)
          throw InputError(f.string() + ": case id \"" + r.id + "\" is also in " + it->second +
                           "; each case may appear once");
      all.insert(all.end(), rows.begin(), rows.end());
    } else {
      all.push_back(ExtractDatasetFeatures(f, settings));
    }
  }
  return all;
}

CaseCurves LoadCurves(const std::vector<fs::path>& files,
                      const std::vector<fit::CaseFeatures>& cases, double default_u_m_m_per_s,
                      const std::string& needed_by) {
  if (files.size() != cases.size())
    throw InputError(needed_by + " needs one dataset (.h5) per case, not feature tables");
  CaseCurves out;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const auto& f = files[i];
    if (f.extension() != ".h5")
      throw InputError(f.string() + ": " + needed_by +
                       " needs datasets (.h5) with their records, not feature tables");
    fit::ImpactRecord rec = ImpactRecordOf(data::ReadDataset(f), f, default_u_m_m_per_s);
    out.records.push_back({rec.t_s, rec.f_kN_per_m});
    fit::GlobalFitCase g;
    g.id = cases[i].id;
    g.impact = cases[i].impact;
    g.u_m_m_per_s = cases[i].u_m_m_per_s > 0 ? cases[i].u_m_m_per_s : default_u_m_m_per_s;
    g.weight = cases[i].weight;
    g.t_s = std::move(rec.t_s);
    g.f_kN_per_m = std::move(rec.f_kN_per_m);
    if (cases[i].f_res_kN_per_m.usable()) g.f_res_kN_per_m = cases[i].f_res_kN_per_m.value;
    g.h_m = std::move(rec.h_m);
    out.curves.push_back(std::move(g));
  }
  return out;
}

int FitExitCode(const fit::FitChainResult& result) {
  int fitted = 0, failed = 0;
  for (const auto& c : result.coefficients) {
    if (c.status == fit::EstimateStatus::kFitted) ++fitted;
    if (c.status == fit::EstimateStatus::kNotConverged) ++failed;
  }
  if (failed > 0) {
    std::cerr << "error: " << failed << " coefficient(s) not fitted: their law did not converge\n";
    return 1;
  }
  if (fitted == 0) {
    std::cerr << "error: the data identify no coefficient (see the table)\n";
    return 1;
  }
  return 0;
}

}  // namespace impactfit::pipeline
