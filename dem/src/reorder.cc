// The sort of the grains by cell (every `reorder_every_rebuilds` rebuilds):
// the grains' arrays permuted into the cell order the rebuild computed
// (old_slot_of_new_), by the rebuild's team out of place or by one thread in
// place.
#include <cstdint>
#include <vector>

#include "engine_core.h"

namespace impactfit::dem {
namespace {

// a_new[k] = a_old[order[k]], in place by following the permutation's cycles.
template <class T>
void PermuteInPlace(std::vector<T>& a, const std::vector<std::uint32_t>& order,
                    std::vector<std::uint8_t>& done) {
  const std::size_t n = a.size();
  done.assign(n, 0);
  for (std::size_t s = 0; s < n; ++s) {
    if (done[s]) continue;
    const T first = a[s];
    std::size_t k = s;
    for (;;) {
      const std::size_t src = order[k];
      done[k] = 1;
      if (src == s) {
        a[k] = first;
        break;
      }
      a[k] = a[src];
      k = src;
    }
  }
}

}  // namespace

void EngineCore::ReorderInTeam(std::size_t lo, std::size_t hi) {
  const std::uint32_t* __restrict order = old_slot_of_new_.data();
  Vec3* __restrict a = pair_spring_.data();
  Vec3* __restrict b = rev_force_.data();
  std::uint32_t* __restrict u = pair_owner_.data();
  for (std::size_t k = lo; k < hi; ++k) {
    const std::uint32_t o = order[k];
    a[k] = pos_[o];
    a[n_ + k] = vel_[o];
    b[k] = force_[o];
    b[n_ + k] = {radius_[o], inv_mass_[o], 0.0};
    u[k] = id_[o];
  }
  TeamBarrier();
  for (std::size_t k = lo; k < hi; ++k) {
    pos_[k] = a[k];
    vel_[k] = a[n_ + k];
    force_[k] = b[k];
    radius_[k] = b[n_ + k].x;
    inv_mass_[k] = b[n_ + k].y;
    id_[k] = u[k];
    slot_of_id_[u[k]] = static_cast<std::uint32_t>(k);
  }
  TeamBarrier();
}

void EngineCore::Reorder() {
  ++reorders_;
  const auto& order = old_slot_of_new_;
  PermuteInPlace(pos_, order, mark_);
  PermuteInPlace(vel_, order, mark_);
  PermuteInPlace(force_, order, mark_);
  PermuteInPlace(radius_, order, mark_);
  PermuteInPlace(inv_mass_, order, mark_);
  PermuteInPlace(id_, order, mark_);
  for (std::size_t k = 0; k < n_; ++k) slot_of_id_[id_[k]] = static_cast<std::uint32_t>(k);
  // grain_contacts_ is recomputed every step; no need to carry it.
}

}  // namespace impactfit::dem
