// The gather pass (engine_core.h, "Force pass"): per block, each grain's
// reverse slots subtracted from its force, the grain-wall contacts added
// (wall_contacts.cc), the coordination probes counted (probes.cc), and the
// block's kick and drift with the per-grain sums of its energies.
#include <omp.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>

#include "avx512_kernels.h"
#include "engine_core.h"
#include "impactfit/core/simd.h"
#include "kick_drift.h"

namespace impactfit::dem {

void IntegrateScratch::Prepare(const Vec3& g) {
  const std::size_t c = 3 * kBlockSize;
  if (g3.size() != c) {
    for (auto* v : {&g3, &mass3, &inv_mass3, &v2, &gx, &d2}) v->assign(c, 0.0);
  }
  for (std::size_t k = 0; k < c; k += 3) {
    g3[k] = g.x;
    g3[k + 1] = g.y;
    g3[k + 2] = g.z;
  }
}

// Kick and drift of one block, component by component (KickDrift over 3·m
// doubles of AoS Vec3 arrays viewed as flat arrays), with the terms of the
// per-grain sums left in the scratch. Each component runs exactly the scalar arithmetic (no FMA
// contraction), so the vector width does not change any bit.
IMPACTFIT_SIMD_CLONES void IntegrateBlock(IntegrateScratch& s, std::size_t m3, double* __restrict force,
                                          double* __restrict vel, double* __restrict pos,
                                          const float* __restrict ref, double k1, double k2, double dt) {
  const double* __restrict g3 = s.g3.data();
  double* __restrict mass3 = s.mass3.data();
  const double* __restrict inv_mass3 = s.inv_mass3.data();
  double* __restrict v2 = s.v2.data();
  double* __restrict gx = s.gx.data();
  double* __restrict d2 = s.d2.data();
#pragma omp simd
  for (std::size_t k = 0; k < m3; ++k) {
    const double mass = 1.0 / inv_mass3[k];  // vectorised here, not per grain
    mass3[k] = mass;
    const KickDriftTerms t = KickDrift(force[k], vel[k], pos[k], ref[k], g3[k], inv_mass3[k], mass, k1, k2, dt);
    v2[k] = t.v2;
    gx[k] = t.gx;
    d2[k] = t.d2;
  }
}

static_assert(std::endian::native == std::endian::little,
              "SubtractReverseForces reads the contact flags as little-endian words");

void EngineCore::GatherIntegrate(bool first, std::size_t first_block, std::size_t last_block) {
  const double k1 = first ? 0.0 : 0.5 * dt_;
  const double k2 = 0.5 * dt_;
  const std::size_t num_walls = walls_.size();
  const std::size_t num_heights = height_wall_.size();
  const std::size_t num_spheres = config_.probes.coordination.size();
  const std::size_t n = n_;
  BlockSums* blocks = block_.data();
  Vec3* block_wall_force = block_wall_force_.data();
  double* block_height = block_height_.data();
  std::int64_t* block_sphere = block_sphere_.data();
  const int thread = omp_get_thread_num();
  for (std::size_t b = first_block; b < last_block; ++b) {
    BlockSums& s = blocks[b];
    double kinetic = 0.0, grav = 0.0, max_disp2 = 0.0;
    bool tripped = s.tripped;
    Vec3* wall_force = block_wall_force + b * num_walls;
    for (std::size_t w = 0; w < num_walls; ++w) wall_force[w] = Vec3{};
    double* height = block_height + b * num_heights;
    for (std::size_t h = 0; h < num_heights; ++h) height[h] = -std::numeric_limits<double>::infinity();
    std::int64_t* sphere = block_sphere + b * num_spheres * 2;
    for (std::size_t k = 0; k < 2 * num_spheres; ++k) sphere[k] = 0;
    const std::size_t begin = b * kBlockSize;
    const std::size_t end = std::min(begin + kBlockSize, n);
    IntegrateScratch& scratch = integrate_scratch_[static_cast<std::size_t>(thread)];
    // (a) Reverse pairs.
    const std::int64_t grain_contacts = SubtractReverseForces(b, begin, end);
    // (b) Grain-wall contacts, over the block's candidates in list order.
    std::uint8_t wall_count[kBlockSize] = {};
    const WallSums walls = WallContacts(b, begin, end, tripped, wall_count);
    // (c) Coordination spheres.
    SumCoordination(b, begin, end, wall_count);
    // The contact force is complete; gravity and the kick-drift follow.
    IntegrateGrains(scratch, begin, end, k1, k2, kinetic, grav, max_disp2);
    s.tripped = tripped;
    s.kinetic = kinetic;
    s.gravitational = grav;
    s.max_disp2 = max_disp2;
    s.contacts = grain_contacts + walls.contacts;
    s.elastic += walls.elastic;
    s.friction += walls.friction;
    s.damping += walls.damping;
  }
}

// Own pairs were summed by the pair pass; subtract the reverse ones in slot
// order. The slots of the pairs not in contact hold +0, and f - (+0) = f
// exactly, so visiting all slots or only those in contact gives the same
// bits; the block picks the faster way from its contacts at the previous
// step. Sparse (e.g. a loose flow: 0.17 contacts per grain for 3.55 slots):
// the contact flags are read 8 at a time as one word (the flag array is
// padded) and only the set bytes are visited. Dense (a pile): every slot, in
// sequence, without branches. Returns the block's grain-grain contacts
// (each counted once, by its owner) and sets each grain's contact count.
std::int64_t EngineCore::SubtractReverseForces(std::size_t b, std::size_t begin, std::size_t end) {
  Vec3* __restrict force = force_.data();
  const std::uint32_t* __restrict rev_offset = rev_offset_.data();
  const Vec3* __restrict rev_force = rev_force_.data();
  const std::uint8_t* __restrict rev_contact = rev_contact_.data();
  std::uint8_t* __restrict grain_contacts = grain_contacts_.data();
  std::int64_t contacts = 0;
  const bool sparse = 8 * block_[b].contacts < static_cast<std::int64_t>(rev_offset[end] - rev_offset[begin]);
  // A sparse block whose reverse slots are all out of contact (a block of
  // grains in free flight) has nothing to subtract: one OR over its flags
  // (8 bytes at a time) instead of a pass per grain.
  bool any_reverse = true;
  if (sparse) {
    std::uint64_t any = 0;
    const std::uint32_t q_end = rev_offset[end];
    std::uint32_t q = rev_offset[begin];
    for (; q + 8 <= q_end; q += 8) {
      std::uint64_t flags;
      std::memcpy(&flags, rev_contact + q, sizeof flags);
      any |= flags;
    }
    for (; q < q_end; ++q) any |= rev_contact[q];
    any_reverse = any != 0;
  }
  if (!any_reverse) {
    for (std::size_t i = begin; i < end; ++i) contacts += grain_contacts[i];
    return contacts;
  }
  const std::uint32_t block_q_end = rev_offset[end];
  for (std::size_t i = begin; i < end; ++i) {
    Vec3 f = force[i];
    const int own = grain_contacts[i];
    int gc = own;
    const std::uint32_t q_end = rev_offset[i + 1];
    if (sparse) {
      for (std::uint32_t q = rev_offset[i]; q < q_end; q += 8) {
        // Bytes 0 or 1, little-endian, 8 at a time; not past the block's
        // slots (the next block's may be written by another thread's
        // fused pair pass).
        std::uint64_t flags = 0;
        if (q + 8 <= block_q_end) {
          std::memcpy(&flags, rev_contact + q, sizeof flags);
        } else {
          for (std::uint32_t k = 0; q + k < block_q_end && k < 8; ++k) {
            flags |= std::uint64_t{rev_contact[q + k]} << (8 * k);
          }
        }
        const std::uint32_t count = q_end - q;
        if (count < 8) flags &= (std::uint64_t{1} << (8 * count)) - 1;
        // The flags are bytes 0 or 1: their sum is the top byte of
        // flags x 0x0101...01 (a multiply, not a library popcount on
        // baseline x86-64).
        gc += static_cast<int>((flags * 0x0101010101010101ULL) >> 56);
        while (flags != 0) {
          f -= rev_force[q + static_cast<std::uint32_t>(std::countr_zero(flags)) / 8];
          flags &= flags - 1;
        }
      }
    } else {
      for (std::uint32_t q = rev_offset[i]; q < q_end; ++q) {
        f -= rev_force[q];
        gc += rev_contact[q];
      }
    }
    force[i] = f;
    grain_contacts[i] = static_cast<std::uint8_t>(std::min(gc, 255));
    contacts += own;
  }
  return contacts;
}

// Gravity and the kick-drift of the grains [begin, end) (their contact force
// complete), with the block's kinetic and gravitational energy and largest
// squared displacement since the last build.
void EngineCore::IntegrateGrains(IntegrateScratch& scratch, std::size_t begin, std::size_t end, double k1,
                                 double k2, double& kinetic, double& grav, double& max_disp2) {
  const double dt = dt_;
  Vec3* __restrict pos = pos_.data();
  Vec3* __restrict vel = vel_.data();
  Vec3* __restrict force = force_.data();
  const FloatVec3* __restrict ref = ref_pos_.data();
  const double* __restrict inv_mass = inv_mass_.data();
  if (avx512_select_) {
    IntegrateBlockAvx512(end - begin, &force[begin].x, &vel[begin].x, &pos[begin].x, &ref[begin].x,
                         inv_mass + begin, xyzr_f_.data() + 4 * begin, config_.gravity_m_per_s2, k1, k2,
                         dt, kinetic, grav, max_disp2);
    return;
  }
  for (std::size_t i = begin; i < end; ++i) {
    const std::size_t k = 3 * (i - begin);
    scratch.inv_mass3[k] = scratch.inv_mass3[k + 1] = scratch.inv_mass3[k + 2] = inv_mass[i];
  }
  // Kick and drift of the whole block over its 3·m contiguous components
  // (SIMD), then the per-grain sums in the order of the scalar expressions
  // (kinetic += 0.5·m·|v|^2, grav -= m·(g·x), max |x - ref|^2): the same
  // bits as one grain at a time.
  IntegrateBlock(scratch, 3 * (end - begin), &force[begin].x, &vel[begin].x, &pos[begin].x, &ref[begin].x,
                 k1, k2, dt);
  for (std::size_t i = begin; i < end; ++i) {
    const std::size_t k = 3 * (i - begin);
    AddGrainSums(scratch.mass3[k], &scratch.v2[k], &scratch.gx[k], &scratch.d2[k], kinetic, grav,
                 max_disp2);
  }
}

}  // namespace impactfit::dem
