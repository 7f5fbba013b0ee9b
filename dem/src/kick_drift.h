// The kick-drift arithmetic of one component and the per-grain sums (private
// to dem/): the one definition shared by the scalar block integration
// (gather_integrate.cc) and the AVX-512 pass's tail (avx512_kernels.cc),
// whose vector body repeats it operation for operation.
#pragma once

#include <algorithm>

namespace impactfit::dem {

// The kick and drift of one component: a = g + f/m, F = f + m·g, v_n = v +
// k1·a, v_{n+1/2} = v_n + k2·a, x_{n+1} = x + dt·v_{n+1/2}; returns the
// terms of the per-grain sums.
struct KickDriftTerms {
  double v2, gx, d2;  // v_n^2, g·x_n, (x_{n+1} - ref)^2
};
[[gnu::always_inline]] inline KickDriftTerms KickDrift(double& force, double& vel, double& pos, float ref,
                                                       double g, double inv_mass, double mass, double k1,
                                                       double k2, double dt) {
  const double f = force;
  const double a = g + inv_mass * f;
  force = f + mass * g;
  const double v_full = vel + k1 * a;
  const double x = pos;
  const double v_half = v_full + k2 * a;
  vel = v_half;
  const double x_new = x + dt * v_half;
  pos = x_new;
  const double d = x_new - static_cast<double>(ref);
  return {v_full * v_full, g * x, d * d};
}

// One grain's terms (its three components') into the block sums, in the
// scalar order: kinetic += 0.5·m·|v|^2, grav -= m·(g·x), max |x - ref|^2.
[[gnu::always_inline]] inline void AddGrainSums(double mass, const double* v2, const double* gx,
                                                const double* d2, double& kinetic, double& grav,
                                                double& max_disp2) {
  kinetic += 0.5 * mass * (v2[0] + v2[1] + v2[2]);
  grav -= mass * (gx[0] + gx[1] + gx[2]);
  max_disp2 = std::max(max_disp2, d2[0] + d2[1] + d2[2]);
}

}  // namespace impactfit::dem
