// How the engine shares its fixed blocks of grains among threads.
//
// Each pass of a step (pair forces, then gather and integration) gives
// thread t the contiguous blocks [bounds[t], bounds[t + 1]). The work per
// block is far from uniform in an impact (the grains at the wall have
// contacts, those upstream fly free), and on a shared host one core can run
// slower than the other, so equal block counts leave one thread waiting at
// the pass's barrier. BalanceBlocks moves the boundaries from each thread's
// measured busy time. Only which thread runs a block changes, never the
// blocks or the order of any sum: results stay bitwise identical.
#pragma once

#include <cstddef>
#include <vector>

namespace impactfit::dem {

// Thread t ran blocks [bounds[t], bounds[t + 1]) and was busy busy[t]
// seconds on them since the last call. Sets the boundaries where the work
// splits evenly, taking it as uniform within each old range (the cumulative
// work is then piecewise linear in the block index), at least one block per
// thread, and clears busy (resized to team). With no usable measurement
// (first call, another block or thread count, a thread with no busy time):
// team ranges of equal block counts, as OpenMP's static schedule.
// Requires 1 <= team <= num_blocks.
void BalanceBlocks(std::vector<std::size_t>& bounds, std::vector<double>& busy,
                   std::size_t num_blocks, std::size_t team);

}  // namespace impactfit::dem
