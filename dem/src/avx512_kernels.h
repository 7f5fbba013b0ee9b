// The engine's AVX-512 kernels (private to dem/), in avx512_kernels.cc: the
// list build's candidate scan, the pair pass's pre-test and the block
// integration. Each evaluates the same IEEE expressions as the scalar code
// it stands for (no FMA), so the results do not depend on the path. They are
// called only when Avx512Available() says the CPU runs them; on a build
// without them (not x86-64 GCC or Clang) that is false and the kernels are
// stubs never called.
#pragma once

#include <cstddef>
#include <cstdint>

#include "impactfit/dem/vec3.h"

namespace impactfit::dem {

// True when this build has the kernels and the CPU has AVX-512 F/VL/BW and
// POPCNT.
bool Avx512Available();

// The candidate test of the list build over the slots [begin, end) of a run
// of cells, 16 at a time: the same single-precision expressions as the
// scalar loop of the rebuild (neighbour_list.cc), |x_i - x_k|^2 < (r_i' +
// r_k)^2 with the squares summed (dx dx + dy dy) + dz dz, and, for the
// grain's own cell, only the grains after it (items[k] > i). Writes the
// hits' slots at `out` in order (storing 16 lanes: out has room past the
// bound) and returns their number.
std::size_t ScanCellRunAvx512(std::uint32_t begin, std::uint32_t end, bool later_only,
                              const float* __restrict px, const float* __restrict py,
                              const float* __restrict pz, const float* __restrict pr,
                              const std::uint32_t* __restrict items, std::uint32_t i, float xi,
                              float yi, float zi, float ri, std::uint32_t* __restrict out);

// Pairs [p_begin, p_end) of a block, 16 at a time: writes the slots and
// owners of the candidates (in pair order) at b_pair/b_owner and returns
// their number. A candidate is a pair that may overlap by the single-
// precision test |x_i - x_j|^2 < (r_i + r_j + slack)^2 on the copy xyzr
// (x, y, z, r per grain; the slack bounds its rounding: the rebuild), or
// that is flagged in contact (it may have just opened). Every overlapping
// pair is a candidate; the caller decides each candidate with the exact
// double-precision test. xyzr is padded by 16 grains; no grain at or past
// owner_end is read but the pairs' second grains.
std::size_t SelectCandidatesAvx512(std::uint32_t p_begin, std::uint32_t p_end,
                                   const std::uint32_t* __restrict nbr,
                                   const std::uint32_t* __restrict owner, std::uint32_t owner_end,
                                   const float* __restrict xyzr, float slack,
                                   const std::uint8_t* __restrict contact,
                                   std::uint32_t* __restrict b_pair, std::uint32_t* __restrict b_owner);

// IntegrateBlock (gather_integrate.cc) and the per-grain sums of the gather
// in one pass over m grains, 8 at a time: the same bits as IntegrateBlock and
// the scalar sums, without their scratch arrays. Also writes the new
// positions in single precision to the first three floats of each grain's
// four in xyzr (the pair pass's copy; the radii stay).
void IntegrateBlockAvx512(std::size_t m, double* __restrict force, double* __restrict vel,
                          double* __restrict pos, const float* __restrict ref,
                          const double* __restrict inv_mass, float* __restrict xyzr, const Vec3& g,
                          double k1, double k2, double dt, double& kinetic, double& grav,
                          double& max_disp2);

}  // namespace impactfit::dem
