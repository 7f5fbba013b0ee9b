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
// seconds on them since the last call. Unless the busiest thread is within
// `tolerance` (a fraction) of the mean, sets the boundaries where the work
// splits evenly, taking it as uniform within each old range (the cumulative
// work is then piecewise linear in the block index), at least one block per
// thread. Clears busy (resized to team). With no usable measurement (first
// call, another block or thread count, a thread with no busy time or a
// non-finite one): team ranges of equal block counts, as OpenMP's static
// schedule. Requires 1 <= team <= num_blocks.
//
// The tolerance keeps a balanced split still: each move hands blocks (and
// their grains' data in the cache) from one core to another, which cost more
// than a few per cent of imbalance in dem_bench's compacted window.
void BalanceBlocks(std::vector<std::size_t>& bounds, std::vector<double>& busy,
                   std::size_t num_blocks, std::size_t team, double tolerance);

}  // namespace impactfit::dem
