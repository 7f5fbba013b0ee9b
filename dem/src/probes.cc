// Probes and energies: each block's coordination-sphere counts (in the
// gather), the block sums reduced in block order into the step's energies,
// wall forces, contact heights and coordination numbers (deterministic for
// any thread count), and the guard rails on the step's result.
#include <algorithm>
#include <cmath>
#include <limits>

#include "engine_core.h"

namespace impactfit::dem {

void EngineCore::SumCoordination(std::size_t b, std::size_t begin, std::size_t end,
                                 const std::uint8_t* wall_count) {
  const std::size_t num_spheres = config_.probes.coordination.size();
  const CoordinationProbe* spheres = config_.probes.coordination.data();
  const Vec3* __restrict pos = pos_.data();
  const std::uint8_t* __restrict grain_contacts = grain_contacts_.data();
  std::int64_t* sphere = block_sphere_.data() + b * num_spheres * 2;
  for (std::size_t k = 0; k < num_spheres; ++k) {
    const double rad2 = spheres[k].radius_m * spheres[k].radius_m;
    for (std::size_t i = begin; i < end; ++i) {
      if (Norm2(pos[i] - spheres[k].centre_m) <= rad2) {
        sphere[2 * k] += 1;
        sphere[2 * k + 1] += grain_contacts[i] + wall_count[i - begin];
      }
    }
  }
}

// The block sums, added in block order, into the step's energies, wall
// forces, contact heights and coordination numbers.
void EngineCore::Measure() {
  const std::size_t nb = num_blocks();
  const std::size_t num_walls = walls_.size();
  const std::size_t num_heights = height_wall_.size();
  const std::size_t num_spheres = coordination_now_.size();
  double kinetic = 0, grav = 0, elastic = 0, friction = 0, damp = 0;
  std::int64_t contacts = 0;
  for (auto& w : wall_force_now_) w = Vec3{};
  for (auto& h : height_now_) h = -std::numeric_limits<double>::infinity();
  std::vector<std::int64_t>& sphere_sums = sphere_scratch_;
  sphere_sums.assign(2 * num_spheres, 0);
  max_disp2_ = 0.0;
  for (std::size_t b = 0; b < nb; ++b) {
    const BlockSums& s = block_[b];
    kinetic += s.kinetic;
    grav += s.gravitational;
    elastic += s.elastic;
    friction += s.friction;
    damp += s.damping;
    contacts += s.contacts;
    max_disp2_ = std::max(max_disp2_, s.max_disp2);
    for (std::size_t w = 0; w < num_walls; ++w) wall_force_now_[w] += block_wall_force_[b * num_walls + w];
    for (std::size_t h = 0; h < num_heights; ++h) {
      height_now_[h] = std::max(height_now_[h], block_height_[b * num_heights + h]);
    }
    for (std::size_t k = 0; k < 2 * num_spheres; ++k) sphere_sums[k] += block_sphere_[b * 2 * num_spheres + k];
  }
  for (auto& h : height_now_) {
    if (!std::isfinite(h)) h = 0.0;  // no qualifying contact: h = 0
  }
  for (std::size_t k = 0; k < num_spheres; ++k) {
    coordination_now_[k] = sphere_sums[2 * k] > 0
                               ? static_cast<double>(sphere_sums[2 * k + 1]) /
                                     static_cast<double>(sphere_sums[2 * k])
                               : std::numeric_limits<double>::quiet_NaN();
  }
  friction_total_ += friction;
  damping_total_ += damp;
  contacts_now_ = contacts;
  energy_.kinetic_J = kinetic;
  energy_.gravitational_J = grav;
  energy_.elastic_J = elastic;
  energy_.friction_dissipated_J = friction_total_;
  energy_.damping_dissipated_J = damping_total_;
  const double total = kinetic + grav + elastic + friction_total_ + damping_total_;
  if (first_step_) {
    initial_total_J_ = total;
    initial_gravitational_J_ = grav;
  }
  energy_.closure_error_J = total - initial_total_J_;
  energy_.gravity_work_J = initial_gravitational_J_ - grav;
}

// False, with the message, when the step tripped a guard rail: an overlap
// beyond max_overlap_fraction (the first block's first) or a non-finite
// energy.
bool EngineCore::CheckGuards(std::string* message) {
  const std::size_t nb = num_blocks();
  const BlockSums* trip = nullptr;
  for (std::size_t b = 0; b < nb && trip == nullptr; ++b) {
    if (block_[b].tripped) trip = &block_[b];
  }
  const bool finite = std::isfinite(energy_.kinetic_J) && std::isfinite(energy_.elastic_J);
  if (trip == nullptr && finite) return true;
  // Only now (the run is over) are the messages composed.
  const std::string where = "DEM blow-up at step " + std::to_string(step_) + " (t = " +
                            FormatNumber(time_s(), 6) + " s): ";
  const std::string cause = "; likely cause: the time step is too large (dt = " + FormatNumber(dt_, 6) +
                            " s, time_step_safety = " + FormatNumber(config_.time_step_safety, 6) + ", " +
                            FormatNumber(steps_per_contact(), 3) +
                            " steps per contact; use a smaller time_step_safety)";
  if (trip != nullptr) {
    const std::string ratio = FormatNumber(trip->trip_ratio, 3);
    const std::string limit = FormatNumber(config_.max_overlap_fraction, 3);
    if (trip->trip_wall) {
      *message = where + "particle " + std::to_string(id_[trip->trip_a]) + " overlaps wall \"" +
                 wall_names_[trip->trip_b] + "\" by " + ratio + " of its radius (limit " + limit +
                 ")" + cause;
    } else {
      *message = where + "particle " + std::to_string(id_[trip->trip_a]) + " overlaps particle " +
                 std::to_string(id_[trip->trip_b]) + " by " + ratio +
                 " of the smaller radius (limit " + limit + ")" + cause;
    }
    return false;
  }
  for (std::size_t i = 0; i < n_; ++i) {
    if (!IsFinite(pos_[i]) || !IsFinite(vel_[i])) {
      *message = where + "particle " + std::to_string(id_[i]) +
                 " has a non-finite position or velocity (NaN)" + cause;
      return false;
    }
  }
  *message = where + "the energy became non-finite (NaN)" + cause;
  return false;
}

}  // namespace impactfit::dem
