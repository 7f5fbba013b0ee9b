// Force-time curves as CSV: columns t_s,force_kN_per_m (time in s, force per
// unit width in kN/m), written atomically.
#pragma once

#include <filesystem>

#include "impactfit/fit/loading_function.h"

namespace impactfit::data {

void WriteCurveCsv(const std::filesystem::path& path, const fit::Curve& curve);

}  // namespace impactfit::data
