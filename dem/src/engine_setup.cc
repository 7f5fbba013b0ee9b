// The engine's construction: the checks of the config, particles and walls,
// the masses, contact rules and time step, the walls' geometry, the
// storage of the probes, and the first neighbour lists; and the engine's
// memory.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <stdexcept>

#include "avx512_kernels.h"
#include "engine_core.h"

namespace impactfit::dem {
namespace {

constexpr double kPi = std::numbers::pi;

Vec3 Normalized(const Vec3& a) { return (1.0 / Norm(a)) * a; }

// Throws impactfit::InputError listing every violation of the config, the
// particles and the walls (engine.h).
void ValidateInputs(const EngineConfig& config, const std::vector<ParticleInit>& particles,
                    const std::vector<Wall>& walls) {
  Violations v = config.Validate();
  if (particles.empty()) v.Add("particles = 0 grains; must hold at least one grain");
  if (particles.size() >= std::numeric_limits<std::uint32_t>::max()) {
    v.Add("particles = " + std::to_string(particles.size()) + " grains; must be < 2^32 - 1");
  }
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const auto& p = particles[i];
    const std::string f = "particles[" + std::to_string(i) + "]";
    if (!(std::isfinite(p.radius_m) && p.radius_m > 0.0)) {
      v.Add(f + ".radius_m = " + FormatNumber(p.radius_m, 6) + "; must be finite and > 0");
    }
    if (!IsFinite(p.position_m)) v.Add(f + ".position_m = non-finite; must be finite");
    if (!IsFinite(p.velocity_m_per_s)) v.Add(f + ".velocity_m_per_s = non-finite; must be finite");
  }
  std::set<std::string> wall_names;
  if (walls.size() > 65535) v.Add("walls = " + std::to_string(walls.size()) + "; must be <= 65535");
  for (std::size_t k = 0; k < walls.size(); ++k) {
    const Wall& w = walls[k];
    const std::string f = "walls[" + std::to_string(k) + "]";
    if (w.name.empty()) {
      v.Add(f + ".name = \"\"; must be a non-empty name");
    } else if (!wall_names.insert(w.name).second) {
      v.Add(f + ".name = \"" + w.name + "\"; must be unique among walls");
    }
    const double nn = Norm(w.normal);
    if (!(std::isfinite(nn) && nn > 0.0)) v.Add(f + ".normal = zero or non-finite; must be a non-zero vector");
    if (!IsFinite(w.point_m)) v.Add(f + ".point_m = non-finite; must be finite");
    if (!(std::isfinite(w.friction) && w.friction >= 0.0)) {
      v.Add(f + ".friction = " + FormatNumber(w.friction, 6) + "; must be finite and >= 0");
    }
    if (w.bounded) {
      const double nu = Norm(w.u_axis);
      if (!(std::isfinite(nu) && nu > 0.0)) {
        v.Add(f + ".u_axis = zero or non-finite; must be a non-zero vector in the plane");
      } else if (nn > 0.0 && std::abs(Dot(w.u_axis, w.normal)) > 1e-9 * nu * nn) {
        v.Add(f + ".u_axis = not perpendicular to the normal; must lie in the wall's plane");
      }
      if (!(w.u_min_m < w.u_max_m)) {
        v.Add(f + ".u_min_m = " + FormatNumber(w.u_min_m, 6) + ", u_max_m = " + FormatNumber(w.u_max_m, 6) +
              "; must satisfy u_min_m < u_max_m");
      }
      if (!(w.v_min_m < w.v_max_m)) {
        v.Add(f + ".v_min_m = " + FormatNumber(w.v_min_m, 6) + ", v_max_m = " + FormatNumber(w.v_max_m, 6) +
              "; must satisfy v_min_m < v_max_m");
      }
    }
  }
  for (std::size_t k = 0; k < config.probes.contact_heights.size(); ++k) {
    const auto& p = config.probes.contact_heights[k];
    if (wall_names.count(p.wall) == 0) {
      v.Add("probes.contact_heights[" + std::to_string(k) + "].wall = \"" + p.wall +
            "\"; must name one of the walls");
    }
  }
  v.ThrowIfAny();
}

}  // namespace

EngineCore::EngineCore(const EngineConfig& config, const std::vector<ParticleInit>& particles,
                       const std::vector<Wall>& walls)
    : config_(config) {
  ValidateInputs(config, particles, walls);
  n_ = particles.size();
  threads_ = config.threads > 0 ? config.threads : omp_get_max_threads();
  // No more threads than blocks: a one-block system runs serially, without
  // the cost of a thread team at every step.
  team_ = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads_), num_blocks()));
  InitParticles(particles);
  InitTimeStep(walls);
  InitWalls(walls);

  const std::size_t nb = num_blocks();
  block_.resize(nb);
  block_wall_force_.resize(nb * walls_.size());
  block_height_.resize(nb * height_wall_.size());
  block_sphere_.resize(nb * config.probes.coordination.size() * 2);
  wall_force_now_.resize(walls_.size());
  height_now_.resize(height_wall_.size());
  coordination_now_.resize(config.probes.coordination.size());
  nbr_offset_.assign(n_ + 1, 0);
  wall_offset_.assign(n_ + 1, 0);
  integrate_scratch_.resize(static_cast<std::size_t>(team_));
  for (IntegrateScratch& sc : integrate_scratch_) sc.Prepare(config_.gravity_m_per_s2);
  Rebuild();
}

// The grains in input order, their masses, the extreme radii and the mean
// diameter.
void EngineCore::InitParticles(const std::vector<ParticleInit>& particles) {
  const double density = config_.material.density_kg_per_m3;
  pos_.resize(n_);
  vel_.resize(n_);
  force_.resize(n_);
  ref_pos_.resize(n_);
  radius_.resize(n_);
  inv_mass_.resize(n_);
  id_.resize(n_);
  slot_of_id_.resize(n_);
  grain_contacts_.assign(n_, 0);
  avx512_select_ = config_.vector_pair_selection && Avx512Available();
  double r_min = std::numeric_limits<double>::infinity();
  double sum_d = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    pos_[i] = particles[i].position_m;
    vel_[i] = particles[i].velocity_m_per_s;
    radius_[i] = particles[i].radius_m;
    const double r = radius_[i];
    inv_mass_[i] = 1.0 / (density * 4.0 / 3.0 * kPi * r * r * r);
    id_[i] = static_cast<std::uint32_t>(i);
    slot_of_id_[i] = static_cast<std::uint32_t>(i);
    r_min = std::min(r_min, r);
    max_radius_m_ = std::max(max_radius_m_, r);
    sum_d += 2.0 * r;
  }
  min_radius_m_ = r_min;
  mean_diameter_m_ = sum_d / static_cast<double>(n_);
}

// The contact rules, the time step and the contact duration over the
// extreme pairs.
void EngineCore::InitTimeStep(const std::vector<Wall>& walls) {
  const double density = config_.material.density_kg_per_m3;
  const MaterialConfig& m = config_.material;
  kn_rule_ = MakeStiffness(m.stiffness_rule, m.normal_stiffness_per_diameter_Pa, mean_diameter_m_);
  kt_rule_ = MakeStiffness(m.stiffness_rule, m.shear_stiffness_per_diameter_Pa, mean_diameter_m_);
  zeta_n_ = DampingRatioFromRestitution(m.normal_restitution);
  zeta_t_ = DampingRatioFromRestitution(m.tangential_restitution);
  damping_ = zeta_n_ > 0.0 || zeta_t_ > 0.0;

  const double r_min = min_radius_m_;
  const double r_max = max_radius_m_;
  auto mass = [&](double r) { return density * 4.0 / 3.0 * kPi * r * r * r; };
  const double k_max = std::max({kn_rule_.Evaluate(r_max, r_max), kn_rule_.Evaluate(r_min, r_min),
                                 kn_rule_.Evaluate(r_min, r_max)});
  dt_ = config_.time_step_safety * std::sqrt(mass(r_min) / k_max);
  shortest_contact_s_ = std::numeric_limits<double>::infinity();
  const double radii[2] = {r_min, r_max};
  for (double a : radii) {
    for (double b : radii) {
      const double meff = mass(a) * mass(b) / (mass(a) + mass(b));
      shortest_contact_s_ = std::min(shortest_contact_s_, kPi * std::sqrt(meff / kn_rule_.Evaluate(a, b)));
    }
    if (!walls.empty()) {
      shortest_contact_s_ = std::min(shortest_contact_s_, kPi * std::sqrt(mass(a) / kn_rule_.EvaluateWall(a)));
    }
  }
}

// The walls' geometry and the contact-height probes' walls.
void EngineCore::InitWalls(const std::vector<Wall>& walls) {
  for (const Wall& w : walls) {
    WallGeometry g{};
    g.point = w.point_m;
    g.normal = Normalized(w.normal);
    g.bounded = w.bounded;
    g.friction = w.friction;
    if (w.bounded) {
      g.u = Normalized(w.u_axis);
      g.v = Cross(g.normal, g.u);
      g.u_min = w.u_min_m;
      g.u_max = w.u_max_m;
      g.v_min = w.v_min_m;
      g.v_max = w.v_max_m;
    }
    walls_.push_back(g);
    wall_names_.push_back(w.name);
  }
  for (const auto& p : config_.probes.contact_heights) {
    height_wall_.push_back(static_cast<std::size_t>(
        std::find(wall_names_.begin(), wall_names_.end(), p.wall) - wall_names_.begin()));
  }
}

std::pair<std::size_t, std::size_t> EngineCore::ThreadBlocks() const {
  const std::size_t thread = static_cast<std::size_t>(omp_get_thread_num());
  const std::size_t team = static_cast<std::size_t>(omp_get_num_threads());
  if (pair_blocks_.size() == team + 1 && pair_blocks_.back() == num_blocks()) {
    return {pair_blocks_[thread], pair_blocks_[thread + 1]};
  }
  return {num_blocks() * thread / team, num_blocks() * (thread + 1) / team};
}

void EngineCore::ThrowTeamTooSmall(int got) const {
  throw std::runtime_error("DEM engine: OpenMP gave " + std::to_string(got) + " threads of the " +
                           std::to_string(team_) +
                           " requested (check OMP_THREAD_LIMIT and OMP_DYNAMIC, or run with fewer threads)");
}


double EngineCore::bytes_per_particle() const {
  std::size_t bytes = 0;
  bytes += Bytes(pos_) + Bytes(vel_) + Bytes(force_) + Bytes(ref_pos_) + Bytes(xyzr_f_) + Bytes(radius_) +
           Bytes(inv_mass_) + Bytes(id_) + Bytes(slot_of_id_) + Bytes(grain_contacts_) +
           Bytes(mark_);
  bytes += Bytes(nbr_offset_) + Bytes(nbr_j_) + Bytes(pair_owner_) + Bytes(pair_contact_) + Bytes(pair_spring_) +
           Bytes(rev_offset_) + Bytes(rev_slot_) +
           Bytes(rev_force_) + Bytes(rev_contact_);
  bytes += Bytes(old_contact_offset_) + Bytes(old_contact_other_) + Bytes(old_contact_spring_);
  bytes += Bytes(wall_offset_) + Bytes(old_wall_offset_) + Bytes(rev_count_) + Bytes(wall_id_) + Bytes(wall_owner_) + Bytes(old_wall_id_) +
           Bytes(wall_contact_) + Bytes(wall_spring_) + Bytes(old_wall_spring_);
  bytes += Bytes(cell_of_) + Bytes(cell_start_) + Bytes(cell_items_) + Bytes(old_slot_of_new_) +
           Bytes(cell_xyzr_);
  for (const auto& v : block_nbr_buf_) bytes += Bytes(v);
  for (const auto& v : block_wall_buf_) bytes += Bytes(v);
  for (const auto& b : batches_) bytes += b.Bytes();
  for (const auto& b : integrate_scratch_) bytes += b.Bytes();
  bytes += Bytes(block_) + Bytes(block_wall_force_) + Bytes(block_height_) + Bytes(block_sphere_) +
           Bytes(sphere_scratch_);
  return static_cast<double>(bytes) / static_cast<double>(n_);
}

}  // namespace impactfit::dem
