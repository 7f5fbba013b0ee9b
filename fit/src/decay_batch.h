// Batched decay function xi(t*) = exp(-c2 t*^c1) (Eq. 12) for the sampled
// curve path. Internal to fit/.
#pragma once

#include <cstddef>

namespace impactfit::fit::internal {

// out[i] = exp(-c2 exp(c1 ln t_star[i])) for t_star[i] >= 0 (t* = 0 gives
// ln 0 = -inf and xi = 1 exactly, for c1 > 0). `out` may alias `t_star`.
// On x86-64 this uses glibc's libmvec vector exp/log (AVX2 when the CPU has
// it, SSE2 otherwise; documented accuracy within 4 ulp), elsewhere std::.
void DecayXiBatch(const double* t_star, std::size_t n, double c1, double c2, double* out);

}  // namespace impactfit::fit::internal
