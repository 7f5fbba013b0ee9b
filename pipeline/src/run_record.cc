#include "impactfit/pipeline/run_record.h"

#include <variant>

#include "impactfit/core/error.h"

namespace impactfit::pipeline {
namespace {

constexpr const char* kTRestKey = "t_rest_s";
constexpr const char* kUmKey = "u_m_m_per_s";
constexpr const char* kUmSourceKey = "u_m_source";

std::optional<double> ConfigDouble(const data::ConfigMap& c, const char* key) {
  if (auto it = c.find(key); it != c.end())
    if (const double* v = std::get_if<double>(&it->second)) return *v;
  return std::nullopt;
}

}  // namespace

std::optional<dem::StopReason> StopReasonFromString(std::string_view text) {
  for (const dem::StopReason r :
       {dem::StopReason::kTimeLimit, dem::StopReason::kAtRest, dem::StopReason::kBlowUp})
    if (dem::ToString(r) == text) return r;
  return std::nullopt;
}

void WriteRunRecord(const RunRecord& r, data::Dataset* ds) {
  ds->stop_reason = r.stop_reason ? std::string(dem::ToString(*r.stop_reason)) : std::string();
  if (r.t_rest_s) ds->config[kTRestKey] = *r.t_rest_s;
  if (r.u_m_m_per_s) ds->config[kUmKey] = *r.u_m_m_per_s;
  if (r.u_m_m_per_s && !r.u_m_source.empty()) ds->config[kUmSourceKey] = r.u_m_source;
}

RunRecord ReadRunRecord(const data::Dataset& ds) {
  RunRecord r;
  r.stop_reason = StopReasonFromString(ds.stop_reason);
  r.t_rest_s = ConfigDouble(ds.config, kTRestKey);
  r.u_m_m_per_s = ConfigDouble(ds.config, kUmKey);
  if (auto it = ds.config.find(kUmSourceKey); it != ds.config.end())
    if (const auto* s = std::get_if<std::string>(&it->second)) r.u_m_source = *s;
  return r;
}

fit::ImpactRecord ImpactRecordOf(const data::Dataset& ds, const std::filesystem::path& file,
                                 double default_u_m_m_per_s) {
  fit::ImpactRecord rec;
  rec.id = ds.id.empty() ? file.stem().string() : ds.id;
  rec.source = data::ToString(ds.source);
  rec.impact = ds.inputs.ToImpactCase();
  const data::Channel* force = ds.series.Find(data::kForceChannel);
  if (force == nullptr || force->components != 1)
    throw InputError(file.string() + ": /time_series has no scalar channel " + data::kForceChannel);
  const RunRecord run = ReadRunRecord(ds);
  rec.t_s = ds.series.t_s;
  rec.f_kN_per_m = force->values;
  if (const data::Channel* h = ds.series.Find(data::kContactHeightChannel);
      h != nullptr && h->components == 1)
    rec.h_m = h->values;
  if (run.stop_reason == dem::StopReason::kAtRest) rec.came_to_rest = true;
  else if (run.stop_reason == dem::StopReason::kTimeLimit) rec.came_to_rest = false;
  rec.t_rest_s = run.t_rest_s;
  rec.u_m_m_per_s = run.u_m_m_per_s.value_or(default_u_m_m_per_s);
  return rec;
}

}  // namespace impactfit::pipeline
