#include "impactfit/data/ingest.h"

#include <cmath>
#include <sstream>

#include "impactfit/core/error.h"
#include "impactfit/fit/signal.h"

namespace impactfit::data {
namespace {

std::string Num(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

bool IsForce(const Channel& c) {
  return c.name == kForceChannel || c.name.starts_with("load_cell_");
}

std::string ForceNames(const TimeSeries& s) {
  std::string out;
  for (const Channel& c : s.channels)
    if (IsForce(c)) out += (out.empty() ? "" : ",") + c.name;
  return out;
}

// Loggers print times with a few decimals: a step is uniform when every step
// is within 1e-4 of the mean one.
constexpr double kUniformTolerance = 1e-4;

ProvenanceStep Resample(TimeSeries* s, double dt_s) {
  const std::vector<double> t_new = fit::UniformTimes(s->t_s.front(), s->t_s.back(), dt_s);
  if (t_new.size() < 2)
    throw InputError("resampling step = " + Num(dt_s) + " s: longer than the record (" +
                     Num(s->t_s.back() - s->t_s.front()) + " s)");
  ProvenanceStep p{"resample",
                   {{"dt_s", dt_s},
                    {"method", std::string("linear")},
                    {"t0_s", t_new.front()},
                    {"samples_before", static_cast<std::int64_t>(s->t_s.size())},
                    {"samples_after", static_cast<std::int64_t>(t_new.size())}}};
  for (Channel& c : s->channels)
    c.values = fit::InterpolateLinear(s->t_s, c.values, t_new, c.components);
  s->t_s = t_new;
  return p;
}

}  // namespace

Violations PreprocessOptions::Validate() const {
  Violations v;
  if (baseline_end_s && !std::isfinite(*baseline_end_s))
    v.Add("baseline_end = " + Num(*baseline_end_s) + " s; must be finite");
  if (detect_onset && !baseline_end_s)
    v.Add(
        "onset detection needs a baseline window: set baseline_end (pre-impact samples "
        "t < baseline_end give sigma)");
  if (detect_onset && !(onset_k_sigma > 0.0 && std::isfinite(onset_k_sigma)))
    v.Add("onset_k_sigma = " + Num(onset_k_sigma) + "; must be > 0");
  if (detect_onset && (onset_sustain_samples < 1 || onset_sustain_samples > 100000))
    v.Add("onset_sustain_samples = " + std::to_string(onset_sustain_samples) +
                "; must be in 1..100000");
  if (lowpass_cutoff_Hz && !(*lowpass_cutoff_Hz > 0.0 && std::isfinite(*lowpass_cutoff_Hz)))
    v.Add("lowpass cutoff = " + Num(*lowpass_cutoff_Hz) + " Hz; must be > 0");
  if (lowpass_cutoff_Hz && (lowpass_order < 1 || lowpass_order > 10))
    v.Add("lowpass order = " + std::to_string(lowpass_order) + "; must be in 1..10");
  if (resample_dt_s && !(*resample_dt_s > 0.0 && std::isfinite(*resample_dt_s)))
    v.Add("resample step = " + Num(*resample_dt_s) + " s; must be > 0");
  return v;
}

ConfigMap PreprocessOptions::ToConfig() const {
  ConfigMap m;
  if (baseline_end_s) m["pre.baseline_end_s"] = *baseline_end_s;
  m["pre.detect_onset"] = std::int64_t{detect_onset ? 1 : 0};
  if (detect_onset) {
    m["pre.onset_k_sigma"] = onset_k_sigma;
    m["pre.onset_sustain_samples"] = std::int64_t{onset_sustain_samples};
  }
  if (lowpass_cutoff_Hz) {
    m["pre.lowpass_cutoff_Hz"] = *lowpass_cutoff_Hz;
    m["pre.lowpass_order"] = std::int64_t{lowpass_order};
  }
  if (resample_dt_s) m["pre.resample_dt_s"] = *resample_dt_s;
  return m;
}

Dataset BuildMeasurementDataset(const MeasurementTable& table, const MeasurementMetadata& meta,
                                const PreprocessOptions& pre, const std::string& id) {
  if (const Violations v = pre.Validate(); !v.empty()) throw InputError(v.Joined());
  Dataset ds;
  ds.inputs = meta.ToCaseInputs();
  ds.id = !id.empty() ? id : !meta.id.empty() ? meta.id : std::string("measurement");
  ds.source = meta.source.value_or(DatasetSource::kFlume);
  ds.config = meta.ToConfig();
  for (const auto& [k, v] : table.reading.parameters) ds.config["csv." + k] = v;
  for (const auto& [k, v] : pre.ToConfig()) ds.config[k] = v;
  ds.provenance.push_back(table.reading);

  TimeSeries s = table.series;
  if (s.Find(kForceChannel) == nullptr) throw std::logic_error("measurement table without force");
  // A stated logging rate must match the record: catches a time column in
  // ms read as s (a factor 1000) and similar mix-ups.
  if (meta.sampling_rate_Hz && s.t_s.size() >= 2) {
    const double mean_dt = (s.t_s.back() - s.t_s.front()) / static_cast<double>(s.t_s.size() - 1);
    const double rate = 1.0 / mean_dt;
    if (std::abs(rate / *meta.sampling_rate_Hz - 1.0) > 0.01)
      throw InputError((meta.origin.empty() ? std::string("metadata") : meta.origin) +
                       ": sampling_rate_Hz = " + Num(*meta.sampling_rate_Hz) +
                       " but the record's mean step " + Num(mean_dt) + " s gives " + Num(rate) +
                       " Hz (within 1 % expected); check the time unit");
  }
  bool changed = false;
  fit::BaselineStats baseline;
  if (pre.baseline_end_s) {
    baseline = fit::MeasureBaseline(s.t_s, s.Find(kForceChannel)->values, *pre.baseline_end_s);
    ProvenanceStep p{"baseline_removal",
                     {{"window_end_s", *pre.baseline_end_s},
                      {"samples", static_cast<std::int64_t>(baseline.samples)},
                      {"offset_kN_per_m", baseline.mean},
                      {"sigma_kN_per_m", baseline.sigma},
                      {"channels", ForceNames(s)}}};
    for (Channel& c : s.channels) {
      if (!IsForce(c)) continue;
      const double offset = c.name == kForceChannel
                                ? baseline.mean
                                : fit::MeasureBaseline(s.t_s, c.values, *pre.baseline_end_s).mean;
      if (c.name != kForceChannel) p.parameters["offset_" + c.name] = offset;
      for (double& x : c.values) x -= offset;
    }
    baseline.mean = 0.0;
    ds.provenance.push_back(std::move(p));
    changed = true;
  }
  if (pre.detect_onset) {
    const std::vector<double>& f = s.Find(kForceChannel)->values;
    const auto sustain = static_cast<std::size_t>(pre.onset_sustain_samples);
    const double threshold = pre.onset_k_sigma * baseline.sigma;
    const auto onset = fit::DetectOnset(f, baseline, baseline.samples, pre.onset_k_sigma, sustain);
    if (!onset)
      throw InputError("no impact onset: the force never stays above k sigma = " + Num(threshold) +
                       " kN/m (k = " + Num(pre.onset_k_sigma) + ") for " + std::to_string(sustain) +
                       " samples after t = " + Num(*pre.baseline_end_s) + " s");
    const double t_on = s.t_s[*onset];
    const auto drop = static_cast<std::ptrdiff_t>(*onset);
    s.t_s.erase(s.t_s.begin(), s.t_s.begin() + drop);
    for (double& t : s.t_s) t -= t_on;
    for (Channel& c : s.channels)
      c.values.erase(c.values.begin(),
                     c.values.begin() + drop * static_cast<std::ptrdiff_t>(c.components));
    ds.provenance.push_back({"onset",
                             {{"k_sigma", pre.onset_k_sigma},
                              {"sustain_samples", std::int64_t{pre.onset_sustain_samples}},
                              {"threshold_kN_per_m", threshold},
                              {"onset_time_s", t_on},
                              {"trimmed_samples", static_cast<std::int64_t>(*onset)}}});
    changed = true;
  }
  bool resampled = false;
  if (pre.lowpass_cutoff_Hz) {
    std::optional<double> dt = fit::UniformStep(s.t_s, kUniformTolerance);
    if (!dt && s.t_s.size() >= 2) {
      if (!pre.resample_dt_s)
        throw InputError(
            "the low-pass filter needs a uniform time step and this record's step "
            "varies; add resampling (resample step, s)");
      ds.provenance.push_back(Resample(&s, *pre.resample_dt_s));
      resampled = true;
      dt = fit::UniformStep(s.t_s, kUniformTolerance);
    }
    if (!dt) throw InputError("the low-pass filter needs at least 2 samples");
    const double fs = 1.0 / *dt;
    {
      Violations v;
      for (auto& m : fit::ValidateLowPass(pre.lowpass_order, *pre.lowpass_cutoff_Hz, fs))
        v.Add(std::move(m));
      v.ThrowIfAny();
    }
    for (Channel& c : s.channels)
      if (IsForce(c))
        c.values = fit::LowPassZeroPhase(c.values, *dt, *pre.lowpass_cutoff_Hz, pre.lowpass_order);
    ds.provenance.push_back({"lowpass",
                             {{"method", std::string("butterworth_forward_backward")},
                              {"cutoff_Hz", *pre.lowpass_cutoff_Hz},
                              {"order", std::int64_t{pre.lowpass_order}},
                              {"sample_rate_Hz", fs},
                              {"channels", ForceNames(s)}}});
    changed = true;
  }
  if (pre.resample_dt_s && !resampled) {
    ds.provenance.push_back(Resample(&s, *pre.resample_dt_s));
    changed = true;
  }
  ds.series = std::move(s);
  if (changed) ds.raw_series = table.series;
  if (const Violations bad = ds.Validate(); !bad.empty())
    throw InputError("the ingested record is not a valid dataset: " + bad.Joined());
  return ds;
}

Dataset IngestMeasurement(const std::filesystem::path& csv, MeasurementCsvOptions csv_options,
                          const MeasurementMetadata& meta, const PreprocessOptions& pre,
                          const std::filesystem::path& output) {
  if (meta.width_m) {
    if (csv_options.width_m && std::abs(*csv_options.width_m - *meta.width_m) > 1e-12)
      throw InputError("--width = " + Num(*csv_options.width_m) +
                       " disagrees with width_m = " + Num(*meta.width_m) + " in " +
                       (meta.origin.empty() ? "the metadata" : meta.origin));
    csv_options.width_m = meta.width_m;
  }
  MeasurementMetadata m = meta;
  if (!m.width_m) m.width_m = csv_options.width_m;
  // Check the metadata before reading the file, so its errors come first.
  m.ToCaseInputs();
  const MeasurementTable table = ReadMeasurementCsv(csv, csv_options);
  Dataset ds = BuildMeasurementDataset(table, m, pre, m.id.empty() ? csv.stem().string() : m.id);
  WriteDataset(output, ds);
  return ds;
}

}  // namespace impactfit::data
