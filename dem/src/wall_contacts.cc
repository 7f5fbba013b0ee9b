// The gather's grain-wall contacts: per block, its wall candidates in list
// order (grain by grain, as the forces and energies are summed), the contact
// law on each touching one, the force into the grain's and the wall's, the
// contact-height probes, and the guard rail on the overlap.
#include <algorithm>
#include <cmath>

#include "engine_core.h"
#include "impactfit/dem/contact_law.h"

namespace impactfit::dem {

EngineCore::WallSums EngineCore::WallContacts(std::size_t b, std::size_t begin, std::size_t end,
                                              bool& tripped, std::uint8_t* wall_count) {
  const double dt = dt_;
  const double guard = config_.max_overlap_fraction;
  const StiffnessCoefficients kn = kn_rule_, kt = kt_rule_;
  const bool damping = damping_;
  const double zn2 = 2.0 * zeta_n_, zt2 = 2.0 * zeta_t_;
  const std::size_t num_walls = walls_.size();
  const std::size_t num_heights = height_wall_.size();
  const std::size_t* height_wall = height_wall_.data();
  const WallGeometry* walls = walls_.data();
  const Vec3* __restrict pos = pos_.data();
  const Vec3* __restrict vel = vel_.data();
  Vec3* __restrict force = force_.data();
  const double* __restrict rad = radius_.data();
  const double* __restrict inv_mass = inv_mass_.data();
  const std::uint8_t* __restrict grain_contacts = grain_contacts_.data();
  const std::uint32_t* __restrict wall_offset = wall_offset_.data();
  const std::uint16_t* __restrict wall_id = wall_id_.data();
  const std::uint32_t* __restrict wall_owner = wall_owner_.data();
  std::uint8_t* __restrict wall_contact = wall_contact_.data();
  Vec3* __restrict wall_spring = wall_spring_.data();
  Vec3* wall_force = block_wall_force_.data() + b * num_walls;
  double* height = block_height_.data() + b * num_heights;
  BlockSums& s = block_[b];
  WallSums sums;
  const std::uint32_t wp_end = wall_offset[end];
  for (std::uint32_t wp = wall_offset[begin]; wp < wp_end; ++wp) {
    const std::size_t i = wall_owner[wp];
    const Vec3 xi = pos[i];
    const double ri = rad[i];
    const std::size_t w = wall_id[wp];
    const WallGeometry& geo = walls[w];
    Vec3 normal;
    double dist;
    bool touching;
    if (!geo.bounded) {
      normal = geo.normal;
      dist = Dot(xi - geo.point, geo.normal);
      touching = dist < ri;
    } else {
      touching = WallContact(geo, xi, &normal, &dist) && dist < ri;
    }
    if (touching) {
      const double overlap = ri - dist;
      ContactCoefficients c;
      c.kn_N_per_m = kn.EvaluateWall(ri);
      c.kt_N_per_m = kt.EvaluateWall(ri);
      c.friction = geo.friction;
      if (damping) {
        const double mass = 1.0 / inv_mass[i];
        c.cn_N_s_per_m = zn2 * std::sqrt(mass * c.kn_N_per_m);
        c.ct_N_s_per_m = zt2 * std::sqrt(mass * c.kt_N_per_m);
      }
      ContactEnergy e;
      Vec3 fw;
      if (c.friction == 0.0 && !damping) {
        // Smooth wall, no dashpot: a normal spring only (no history).
        fw = (c.kn_N_per_m * overlap) * normal;
        e.elastic_J = 0.5 * c.kn_N_per_m * overlap * overlap;
      } else {
        fw = LinearContactForce(normal, overlap, vel[i], c, dt, wall_spring[wp], e);
      }
      wall_contact[wp] = 1;
      force[i] += fw;
      wall_force[w] -= fw;
      sums.elastic += e.elastic_J;
      sums.friction += e.friction_J;
      sums.damping += e.damping_J;
      ++wall_count[i - begin];
      ++sums.contacts;
      if (grain_contacts[i] > 0) {
        const double z = xi.z - dist * normal.z;
        for (std::size_t h = 0; h < num_heights; ++h) {
          if (height_wall[h] == w) height[h] = std::max(height[h], z);
        }
      }
      if (!(overlap <= guard * ri) && !tripped) {
        tripped = true;
        s.trip_wall = true;
        s.trip_a = static_cast<std::uint32_t>(i);
        s.trip_b = static_cast<std::uint32_t>(w);
        s.trip_ratio = overlap / ri;
      }
    } else if (wall_contact[wp]) {
      sums.friction += 0.5 * kt.EvaluateWall(ri) * Norm2(wall_spring[wp]);
      wall_spring[wp] = Vec3{};
      wall_contact[wp] = 0;
    }
  }
  return sums;
}

}  // namespace impactfit::dem
