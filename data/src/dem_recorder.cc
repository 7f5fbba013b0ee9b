#include "impactfit/data/dem_recorder.h"

#include <cmath>

namespace impactfit::data {
namespace {

Channel Make(const char* name, const char* unit, std::size_t components) {
  Channel c;
  c.name = name;
  c.unit = unit;
  c.components = components;
  return c;
}

enum : std::size_t { kForce, kHeight, kCoordination, kKinetic, kAudit, kObstacleN, kBaseN };

}  // namespace

ParticleState ToParticleState(const std::vector<dem::ParticleInit>& grains, double time_s) {
  ParticleState p;
  p.time_s = time_s;
  for (const auto& g : grains) {
    p.positions_m.push_back({g.position_m.x, g.position_m.y, g.position_m.z});
    p.velocities_m_per_s.push_back(
        {g.velocity_m_per_s.x, g.velocity_m_per_s.y, g.velocity_m_per_s.z});
    p.radii_m.push_back(g.radius_m);
  }
  return p;
}

DemRecorder::DemRecorder(double channel_width_m, double initial_kinetic_J,
                         std::string obstacle_wall, std::string base_wall,
                         std::string height_probe, std::string coordination_probe)
    : width_m_(channel_width_m),
      initial_kinetic_J_(initial_kinetic_J),
      obstacle_(std::move(obstacle_wall) + ".force"),
      base_(std::move(base_wall) + ".force"),
      height_(std::move(height_probe)),
      coordination_(std::move(coordination_probe)) {
  series_.channels = {Make(kForceChannel, "kN/m", 1),
                      Make(kContactHeightChannel, "m", 1),
                      Make(kCoordinationChannel, "1", 1),
                      Make(kKineticEnergyChannel, "J", 1),
                      Make(kEnergyAuditChannel, "1", 1),
                      Make("obstacle_force_N", "N", 3),
                      Make("base_force_N", "N", 3)};
}

void DemRecorder::OnSample(const dem::Sample& s) {
  series_.t_s.push_back(s.end_time_s - 0.5 * s.interval_s);
  double force_x = 0, height = 0, coordination = 0, kinetic = 0;
  std::array<double, 3> obstacle{0, 0, 0}, base{0, 0, 0};
  for (const auto& r : s.readings) {
    if (r.name == obstacle_) {
      obstacle = r.value;
      force_x = r.value[0];
    } else if (r.name == base_) {
      base = r.value;
    } else if (r.name == height_) {
      height = r.value[0];
    } else if (r.name == coordination_) {
      coordination = r.value[0];
    } else if (r.quantity == "kinetic_energy") {
      kinetic = r.value[0];
    }
  }
  const double scale = s.energy.gravity_work_J + initial_kinetic_J_;
  last_force_kN_per_m_ = force_x / width_m_ / 1000.0;
  last_audit_ = scale > 0 ? s.energy.closure_error_J / scale : 0.0;
  auto& ch = series_.channels;
  ch[kForce].values.push_back(last_force_kN_per_m_);
  ch[kHeight].values.push_back(height);
  ch[kCoordination].values.push_back(coordination);
  ch[kKinetic].values.push_back(kinetic);
  ch[kAudit].values.push_back(last_audit_);
  ch[kObstacleN].values.insert(ch[kObstacleN].values.end(), obstacle.begin(), obstacle.end());
  ch[kBaseN].values.insert(ch[kBaseN].values.end(), base.begin(), base.end());
}

}  // namespace impactfit::data
