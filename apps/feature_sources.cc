#include "feature_sources.h"

#include <algorithm>

#include "impactfit/core/error.h"
#include "impactfit/data/features_csv.h"

namespace impactfit::apps {
namespace fs = std::filesystem;

std::vector<fs::path> ExpandInputs(const std::vector<std::string>& inputs) {
  std::vector<fs::path> files;
  for (const auto& in : inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      std::vector<fs::path> found;
      for (const auto& e : fs::directory_iterator(in, ec)) {
        const auto ext = e.path().extension();
        if (e.is_regular_file() && (ext == ".h5" || ext == ".csv") &&
            e.path().filename().string().front() != '.')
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

std::vector<fit::CaseFeatures> LoadFeatures(const std::vector<fs::path>& files) {
  std::vector<fit::CaseFeatures> all;
  for (const auto& f : files) {
    if (f.extension() == ".csv") {
      auto rows = data::ReadFeaturesCsv(f);
      all.insert(all.end(), rows.begin(), rows.end());
    } else {
      throw InputError(f.string() +
                       ": not a feature table (.csv); datasets (.h5) need `impactfit extract`");
    }
  }
  return all;
}

}  // namespace impactfit::apps
