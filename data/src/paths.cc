#include "impactfit/data/paths.h"

#include <cstdlib>
#include <system_error>

#include "impactfit/core/error.h"
#include "impactfit/core/version.h"

namespace impactfit::data {
namespace fs = std::filesystem;

fs::path PackagedDataDir() {
  std::error_code ec;
  if (const char* env = std::getenv("IMPACTFIT_DATA_DIR"); env != nullptr && *env != '\0') {
    if (!fs::is_directory(env, ec))
      throw InputError(std::string("IMPACTFIT_DATA_DIR = ") + env + ": not a folder");
    return env;
  }
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "impactfit";
    if (fs::is_directory(installed / "coefficients", ec)) return installed;
  }
  return kSourceDataDir;
}

fs::path PublishedCoefficientsPath() {
  return PackagedDataDir() / "coefficients" / "published.json";
}

fs::path DefaultCampaignPath() { return PackagedDataDir() / "campaigns" / "paper80.csv"; }

}  // namespace impactfit::data
