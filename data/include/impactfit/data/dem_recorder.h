// Records the samples of a DEM impact run (dem::RecordSink) as the time
// series of a dataset (dataset.h). Each sample is an average over one output
// interval; it is stamped at the interval's midpoint.
// Channels: force_kN_per_m (x force of the grains on the obstacle over the
// channel width), contact_height_m, coordination, kinetic_energy_J,
// energy_audit_error (closure error relative to the work done by gravity plus
// the initial kinetic energy), obstacle_force_N and base_force_N (vectors).
#pragma once

#include <string>
#include <vector>

#include "impactfit/data/dataset.h"
#include "impactfit/dem/engine.h"
#include "impactfit/dem/record_sink.h"

namespace impactfit::data {

// The grains of a DEM run at time `time_s` as a dataset's particle state.
ParticleState ToParticleState(const std::vector<dem::ParticleInit>& grains, double time_s);

class DemRecorder : public dem::RecordSink {
 public:
  // `channel_width_m` converts the obstacle force to kN/m; probe and wall
  // names as attached by impact::MakeImpactSetup.
  DemRecorder(double channel_width_m, double initial_kinetic_J, std::string obstacle_wall,
              std::string base_wall, std::string height_probe, std::string coordination_probe);

  void OnSample(const dem::Sample& sample) override;

  const TimeSeries& series() const { return series_; }
  std::size_t samples() const { return series_.t_s.size(); }
  // Last sample's values (for progress lines and stop reporting).
  double last_force_kN_per_m() const { return last_force_kN_per_m_; }
  double last_energy_audit_error() const { return last_audit_; }

 private:
  double width_m_, initial_kinetic_J_;
  std::string obstacle_, base_, height_, coordination_;
  TimeSeries series_;
  double last_force_kN_per_m_ = 0, last_audit_ = 0;
};

}  // namespace impactfit::data
