#include "block_balance.h"

#include <algorithm>
#include <cmath>

namespace impactfit::dem {

void BalanceBlocks(std::vector<std::size_t>& bounds, std::vector<double>& busy,
                   std::size_t num_blocks, std::size_t team, double tolerance) {
  const bool measured =
      bounds.size() == team + 1 && bounds.front() == 0 && bounds.back() == num_blocks &&
      busy.size() == team &&
      std::all_of(busy.begin(), busy.end(), [](double t) { return std::isfinite(t) && t > 0.0; });
  if (team <= 1 || !measured) {
    bounds.assign(team + 1, 0);
    for (std::size_t t = 0; t <= team; ++t) bounds[t] = num_blocks * t / std::max<std::size_t>(team, 1);
    busy.assign(team, 0.0);
    return;
  }
  std::vector<double> cumulative(team + 1, 0.0);
  for (std::size_t t = 0; t < team; ++t) cumulative[t + 1] = cumulative[t] + busy[t];
  const double busiest = *std::max_element(busy.begin(), busy.end());
  if (busiest <= (1.0 + tolerance) * cumulative[team] / static_cast<double>(team)) {
    busy.assign(team, 0.0);
    return;
  }
  std::vector<std::size_t> next(team + 1, 0);
  next[team] = num_blocks;
  std::size_t r = 0;  // the old range holding the new boundary
  for (std::size_t t = 1; t < team; ++t) {
    const double target = cumulative[team] * static_cast<double>(t) / static_cast<double>(team);
    while (r + 1 < team && cumulative[r + 1] < target) ++r;
    const double lo = static_cast<double>(bounds[r]);
    const double hi = static_cast<double>(bounds[r + 1]);
    const double at = lo + (hi - lo) * (target - cumulative[r]) / busy[r];
    const auto b = static_cast<std::size_t>(std::max(0.0, std::round(at)));
    next[t] = std::clamp(b, next[t - 1] + 1, num_blocks - (team - t));
  }
  bounds = next;
  busy.assign(team, 0.0);
}

}  // namespace impactfit::dem
