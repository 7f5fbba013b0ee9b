// A larger packing at the paper's resolution (D/h0 = 1/15) and the paper's
// lowest porosity: ~10,000 grains.
#include <gtest/gtest.h>

#include "impactfit/scene/packing.h"

namespace impactfit::scene {
namespace {

TEST(PackingSlow, PaperResolutionAtLowestPorosity) {
  SceneConfig c;
  c.h0_m = 3;
  c.alpha0_deg = 60;
  c.L_m = 20;
  c.n0 = 0.40;
  c.D_m = 0.2;
  c.seed = 3;
  const Packing p = GeneratePacking(c);
  EXPECT_EQ(static_cast<double>(p.size()), c.ExpectedParticleCount());
  EXPECT_GT(p.size(), 9000u);
  EXPECT_NEAR(p.porosity, 0.40, 1e-12);
  const GapReport r = CheckGaps(p, c.Geometry().BoundaryPlanes());
  EXPECT_EQ(r.overlapping_pairs, 0);
  EXPECT_EQ(r.plane_violations, 0);
  EXPECT_GE(r.min_pair_gap_m, 0.0);
  EXPECT_GE(r.min_plane_gap_m, 0.0);
  // Every grain has neighbours to check: the cell list is not vacuous.
  EXPECT_GT(r.close_pairs, static_cast<std::int64_t>(5 * p.size()));
  double mean_d = 0;
  for (const double rad : p.radius_m) mean_d += 2 * rad;
  EXPECT_NEAR(mean_d / static_cast<double>(p.size()), 0.2, 0.03 * 0.2);
}

}  // namespace
}  // namespace impactfit::scene
