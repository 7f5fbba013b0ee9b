// What the engine reports every output interval, and the interface through
// which it reports (data/ implements it for HDF5; dem/ writes no files).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "impactfit/dem/vec3.h"

namespace impactfit::dem {

// Energy audit [J]. Gravitational energy is -m·g·x summed over the grains
// (its zero is the origin); dissipated terms accumulate from t = 0.
// closure_error_J = (kinetic + gravitational + elastic + friction + damping)
// - the same sum at t = 0; it measures the integrator's energy error.
struct EnergyAudit {
  double kinetic_J = 0.0;
  double gravitational_J = 0.0;
  double elastic_J = 0.0;
  double friction_dissipated_J = 0.0;
  double damping_dissipated_J = 0.0;
  double closure_error_J = 0.0;
  double gravity_work_J = 0.0;  // work done by gravity since t = 0
};

// One named probe reading. components is 1 (scalar) or 3 (vector).
struct ProbeReading {
  std::string name;
  std::string quantity;  // "wall_force", "contact_height", "coordination", "kinetic_energy"
  std::string unit;      // "N", "m", "-", "J"
  int components = 1;
  std::array<double, 3> value{0.0, 0.0, 0.0};
};

// Averages over the steps of one output interval (the times t_n of the steps
// n with end_time_s - interval_s < t_n + dt/2 <= end_time_s).
struct Sample {
  std::int64_t index = 0;  // 0, 1, 2, ...
  double end_time_s = 0.0;
  double interval_s = 0.0;
  std::int64_t steps_averaged = 0;
  // Force of the grains on each wall ("<wall>.force"), each contact-height
  // and coordination probe by its name, and "kinetic_energy".
  std::vector<ProbeReading> readings;
  EnergyAudit energy;
  // Contacts per grain: grain-grain contacts counted once, plus grain-wall
  // contacts (the mean coordination number is about twice this).
  double contacts_per_particle = 0.0;
};

class RecordSink {
 public:
  virtual ~RecordSink() = default;
  virtual void OnSample(const Sample& sample) = 0;
};

}  // namespace impactfit::dem
