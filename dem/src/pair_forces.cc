// The pair pass (engine_core.h, "Force pass"): per block, the overlapping
// pairs selected into a structure-of-arrays batch, the contact law evaluated
// on it with SIMD, and the forces scattered in pair-list order into the
// owners' forces and the pairs' reverse slots.
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "avx512_kernels.h"
#include "engine_core.h"
#include "impactfit/core/simd.h"
#include "impactfit/dem/contact_law.h"

namespace impactfit::dem {

// The contact kernel over a batch of overlapping pairs, in structure-of-
// arrays form, so that the compiler evaluates several contacts per vector
// instruction (square roots and divisions included). Each lane runs exactly
// the scalar LinearContactForce, so results do not depend on the vector width
// (no FMA contraction: the build uses ISO C++, -ffp-contract=off) and the
// kernel stays the one tested in contact_law_test.cc.
// Cloned for AVX2 and AVX-512 with run-time dispatch (the binary still runs
// on any x86-64); -ffp-contract=off keeps every clone bit-identical.
template <bool kDamping>
IMPACTFIT_SIMD_CLONES void ContactBatchKernel(ContactBatch& b, std::size_t m, const StiffnessCoefficients& kn,
                        const StiffnessCoefficients& kt, double mu, double zn2, double zt2,
                        double dt) {
  double* __restrict dx = b.dx.data();
  double* __restrict dy = b.dy.data();
  double* __restrict dz = b.dz.data();
  double* __restrict rs = b.rs.data();
  double* __restrict rr = b.rr.data();
  double* __restrict meff = b.meff.data();
  double* __restrict vx = b.vx.data();
  double* __restrict vy = b.vy.data();
  double* __restrict vz = b.vz.data();
  double* __restrict sx = b.sx.data();
  double* __restrict sy = b.sy.data();
  double* __restrict sz = b.sz.data();
  double* __restrict fx = b.fx.data();
  double* __restrict fy = b.fy.data();
  double* __restrict fz = b.fz.data();
  double* __restrict overlap = b.overlap.data();
  double* __restrict elastic = b.elastic.data();
  double* __restrict friction = b.friction.data();
  double* __restrict damping = b.damping.data();
#pragma omp simd
  for (std::size_t k = 0; k < m; ++k) {
    const double dist = std::sqrt(dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k]);
    const double inv = 1.0 / dist;
    const Vec3 n{inv * dx[k], inv * dy[k], inv * dz[k]};
    const double ov = rs[k] - dist;
    ContactCoefficients c;
    c.kn_N_per_m = kn.a_N_per_m2 * rr[k] + kn.b_N_per_m2 * rs[k] + kn.c_N_per_m;
    c.kt_N_per_m = kt.a_N_per_m2 * rr[k] + kt.b_N_per_m2 * rs[k] + kt.c_N_per_m;
    c.friction = mu;
    if constexpr (kDamping) {
      c.cn_N_s_per_m = zn2 * std::sqrt(meff[k] * c.kn_N_per_m);
      c.ct_N_s_per_m = zt2 * std::sqrt(meff[k] * c.kt_N_per_m);
    }
    Vec3 spring{sx[k], sy[k], sz[k]};
    ContactEnergy e;
    const Vec3 f = LinearContactForce(n, ov, {vx[k], vy[k], vz[k]}, c, dt, spring, e);
    fx[k] = f.x;
    fy[k] = f.y;
    fz[k] = f.z;
    sx[k] = spring.x;
    sy[k] = spring.y;
    sz[k] = spring.z;
    overlap[k] = ov;
    elastic[k] = e.elastic_J;
    friction[k] = e.friction_J;
    damping[k] = e.damping_J;
  }
}

// 1. The overlapping pairs of the block's rows into the batch; the pairs
//    whose contact has just opened reset (their remaining tangential spring
//    energy is lost, into `friction`).
std::size_t EngineCore::SelectPairs(std::size_t blk, ContactBatch& batch, double& friction) {
  const bool damping = damping_;
  const StiffnessCoefficients kt = kt_rule_;
  const Vec3* __restrict pos = pos_.data();
  const Vec3* __restrict vel = vel_.data();
  const double* __restrict rad = radius_.data();
  const double* __restrict inv_mass = inv_mass_.data();
  const std::uint32_t* __restrict offset = nbr_offset_.data();
  const std::uint32_t* __restrict nbr = nbr_j_.data();
  std::uint8_t* __restrict contact = pair_contact_.data();
  Vec3* __restrict spring = pair_spring_.data();
  const std::uint32_t* __restrict rev_slot = rev_slot_.data();
  Vec3* __restrict rev_force = rev_force_.data();
  std::uint8_t* __restrict rev_contact = rev_contact_.data();
  Vec3* __restrict own_force = force_.data();
  std::uint8_t* __restrict own_contacts = grain_contacts_.data();
  const std::size_t begin = blk * kBlockSize;
  const std::size_t end = std::min(begin + kBlockSize, n_);
  std::uint32_t* __restrict b_pair = batch.pair.data();
  std::uint32_t* __restrict b_owner = batch.owner.data();
  double* __restrict b_dx = batch.dx.data();
  double* __restrict b_dy = batch.dy.data();
  double* __restrict b_dz = batch.dz.data();
  double* __restrict b_rs = batch.rs.data();
  double* __restrict b_rr = batch.rr.data();
  double* __restrict b_rmin = batch.rmin.data();
  double* __restrict b_meff = batch.meff.data();
  double* __restrict b_vx = batch.vx.data();
  double* __restrict b_vy = batch.vy.data();
  double* __restrict b_vz = batch.vz.data();
  double* __restrict b_sx = batch.sx.data();
  double* __restrict b_sy = batch.sy.data();
  double* __restrict b_sz = batch.sz.data();
  // A contact that opened: its remaining tangential spring energy is lost.
  auto open_contact = [&](std::uint32_t p, double ri, double rj) {
    const double rs = ri + rj;
    const double rr = ri * rj / rs;
    const double ktp = kt.a_N_per_m2 * rr + kt.b_N_per_m2 * rs + kt.c_N_per_m;
    friction += 0.5 * ktp * Norm2(spring[p]);
    spring[p] = Vec3{};
    contact[p] = 0;
    rev_force[rev_slot[p]] = Vec3{};
    rev_contact[rev_slot[p]] = 0;
  };
  for (std::size_t i = begin; i < end; ++i) {
    own_force[i] = Vec3{};
    own_contacts[i] = 0;
  }
  // The overlapping pair (p, owner i) as batch row k.
  auto fill = [&](std::size_t k, std::uint32_t p, std::uint32_t i, std::uint32_t j, const Vec3& d,
                  double ri, double rj, double rs) {
    b_pair[k] = p;
    b_owner[k] = i;
    b_dx[k] = d.x;
    b_dy[k] = d.y;
    b_dz[k] = d.z;
    b_rs[k] = rs;
    b_rr[k] = ri * rj / rs;
    b_rmin[k] = std::min(ri, rj);
    if (damping) b_meff[k] = 1.0 / (inv_mass[i] + inv_mass[j]);
    const Vec3 v = vel[i] - vel[j];
    b_vx[k] = v.x;
    b_vy[k] = v.y;
    b_vz[k] = v.z;
    b_sx[k] = spring[p].x;
    b_sy[k] = spring[p].y;
    b_sz[k] = spring[p].z;
  };
  std::size_t m = 0;
  if (avx512_select_) {
    // 1a. The candidates (a superset of the overlapping pairs, plus the
    //     pairs flagged in contact) by the single-precision pre-test; then
    //     each decided by the exact test, written to the batch (compacted
    //     in place: row m <= candidate k) and m moved on only if it
    //     overlaps; a flagged one that does not has just opened.
    const std::size_t num = SelectCandidatesAvx512(offset[begin], offset[end], nbr, pair_owner_.data(),
                                                   static_cast<std::uint32_t>(end), xyzr_f_.data(),
                                                   select_slack_, contact, b_pair, b_owner);
    for (std::size_t k = 0; k < num; ++k) {
      const std::uint32_t p = b_pair[k];
      const std::uint32_t i = b_owner[k];
      const std::uint32_t j = nbr[p];
      const Vec3 d = pos[i] - pos[j];
      const double ri = rad[i], rj = rad[j];
      const double rs = ri + rj;
      const bool overlapping = Norm2(d) < rs * rs;
      fill(m, p, i, j, d, ri, rj, rs);
      m += overlapping ? 1 : 0;
      if (!overlapping & (contact[p] != 0)) open_contact(p, ri, rj);
    }
  } else {
    // 1a. The overlapping pairs' slots and owners, in pair order,
    //     branch-free: every listed pair is written at slot m, and m moves
    //     on only for an overlapping one (in piles a third of the pairs
    //     overlap, so a branch on the test is mispredicted often). The rare
    //     branch left is the contact that has just opened.
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3 xi = pos[i];
      const double ri = rad[i];
      for (std::uint32_t p = offset[i]; p < offset[i + 1]; ++p) {
        const std::uint32_t j = nbr[p];
        const Vec3 d = xi - pos[j];
        const double rs = ri + rad[j];
        const bool overlapping = Norm2(d) < rs * rs;
        b_pair[m] = p;
        b_owner[m] = static_cast<std::uint32_t>(i);
        m += overlapping ? 1 : 0;
        if (!overlapping & (contact[p] != 0)) open_contact(p, ri, rad[j]);
      }
    }
    // 1b. The overlapping pairs' data into the batch.
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint32_t p = b_pair[k];
      const std::uint32_t i = b_owner[k];
      const std::uint32_t j = nbr[p];
      const double ri = rad[i], rj = rad[j];
      fill(k, p, i, j, pos[i] - pos[j], ri, rj, ri + rj);
    }
  }
  return m;
}

void EngineCore::ComputePairForces(std::size_t first_block, std::size_t last_block) {
  const double dt = dt_;
  const double mu = config_.material.grain_friction;
  const double guard = config_.max_overlap_fraction;
  const StiffnessCoefficients kn = kn_rule_, kt = kt_rule_;
  const bool damping = damping_;
  const double zn2 = 2.0 * zeta_n_, zt2 = 2.0 * zeta_t_;
  const std::uint32_t* __restrict nbr = nbr_j_.data();
  std::uint8_t* __restrict contact = pair_contact_.data();
  Vec3* __restrict spring = pair_spring_.data();
  const std::uint32_t* __restrict rev_slot = rev_slot_.data();
  Vec3* __restrict rev_force = rev_force_.data();
  std::uint8_t* __restrict rev_contact = rev_contact_.data();
  Vec3* __restrict own_force = force_.data();
  std::uint8_t* __restrict own_contacts = grain_contacts_.data();
  const int thread = omp_get_thread_num();
  for (std::size_t blk = first_block; blk < last_block; ++blk) {
    BlockSums& s = block_[blk];
    ContactBatch& batch = batches_[static_cast<std::size_t>(thread)];
    double elastic = 0.0, friction = 0.0, damp = 0.0;
    s.tripped = false;
    // 1. The overlapping pairs into the batch.
    const std::size_t m = SelectPairs(blk, batch, friction);
    // 2. The contact law, vectorised over the batch.
    if (damping) {
      ContactBatchKernel<true>(batch, m, kn, kt, mu, zn2, zt2, dt);
    } else {
      ContactBatchKernel<false>(batch, m, kn, kt, mu, zn2, zt2, dt);
    }
    // 3. Scatter in batch (= pair list) order: deterministic sums.
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint32_t p = batch.pair[k];
      const std::uint32_t i = batch.owner[k];
      const Vec3 f{batch.fx[k], batch.fy[k], batch.fz[k]};
      const std::uint32_t q = rev_slot[p];
      rev_force[q] = f;
      rev_contact[q] = 1;
      spring[p] = {batch.sx[k], batch.sy[k], batch.sz[k]};
      contact[p] = 1;
      own_force[i] += f;
      if (own_contacts[i] < 255) ++own_contacts[i];
      elastic += batch.elastic[k];
      friction += batch.friction[k];
      damp += batch.damping[k];
      if (!(batch.overlap[k] <= guard * batch.rmin[k]) && !s.tripped) {
        s.tripped = true;
        s.trip_wall = false;
        s.trip_a = i;
        s.trip_b = nbr[p];
        s.trip_ratio = batch.overlap[k] / batch.rmin[k];
      }
    }
    s.elastic = elastic;
    s.friction = friction;
    s.damping = damp;
  }
}

}  // namespace impactfit::dem
