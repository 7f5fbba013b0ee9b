#include "impactfit/scene/packing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <cstring>
#include <limits>
#include <numeric>

#include "impactfit/core/error.h"

namespace impactfit::scene {
namespace {

SceneConfig Case(double alpha0, double n0, double D = 0.1, double L = 3, double h0 = 1) {
  SceneConfig c;
  c.h0_m = h0;
  c.alpha0_deg = alpha0;
  c.L_m = L;
  c.n0 = n0;
  c.D_m = D;
  c.seed = 7;
  return c;
}

// Smallest gaps by brute force over all pairs, with the prism written out
// from its definition (not from BoundaryPlanes).
struct BruteGaps {
  double pair = std::numeric_limits<double>::infinity();
  double plane = std::numeric_limits<double>::infinity();
};

BruteGaps Brute(const Packing& p, const SceneConfig& c) {
  BruteGaps g;
  const double a = c.alpha0_deg * std::numbers::pi / 180.0;
  const double s = c.alpha0_deg == 90 ? 1.0 : std::sin(a);
  const double co = c.alpha0_deg == 90 ? 0.0 : std::cos(a);
  const double b = c.width_factor * c.D_m;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double x = p.x_m[i], y = p.y_m[i], z = p.z_m[i], r = p.radius_m[i];
    for (const double d : {x + c.L_m, -(x * s + z * co), z, c.h0_m - z, y, b - y})
      g.plane = std::min(g.plane, d - r);
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double dx = x - p.x_m[j], dy = y - p.y_m[j], dz = z - p.z_m[j];
      g.pair = std::min(g.pair, std::sqrt(dx * dx + dy * dy + dz * dz) - r - p.radius_m[j]);
    }
  }
  return g;
}

double SolidVolume(const Packing& p) {
  double v = 0;
  for (const double r : p.radius_m) v += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  return v;
}

struct PorosityCase {
  double alpha0, n0, D, L;
};

class PackingPorosity : public ::testing::TestWithParam<PorosityCase> {};

TEST_P(PackingPorosity, ReachesTargetWithoutAnyOverlap) {
  const auto& pc = GetParam();
  const SceneConfig c = Case(pc.alpha0, pc.n0, pc.D, pc.L);
  const Packing p = GeneratePacking(c);
  ASSERT_EQ(static_cast<double>(p.size()), c.ExpectedParticleCount());
  // Porosity from our own sum and the exact prism volume.
  const double t = std::tan(pc.alpha0 * std::numbers::pi / 180.0);
  const double volume = c.width_factor * c.D_m * (c.L_m * c.h0_m - (pc.alpha0 == 90 ? 0 : 0.5 * c.h0_m * c.h0_m / t));
  const double porosity = 1.0 - SolidVolume(p) / volume;
  EXPECT_NEAR(porosity, pc.n0, 0.003);
  EXPECT_NEAR(p.porosity, porosity, 1e-12);
  EXPECT_NEAR(p.prism_volume_m3, volume, 1e-12);
  // The solid volume is scaled to be exact, not just within the tolerance.
  EXPECT_NEAR(porosity, pc.n0, 1e-12);

  const BruteGaps g = Brute(p, c);
  EXPECT_GE(g.pair, 0.0);
  EXPECT_GE(g.plane, 0.0);
  // The generator stops with gaps >= 0.99 inflation r (inflation 1e-4).
  EXPECT_GT(std::min(g.pair, g.plane), 0.99e-4 * 0.5 * c.MinDiameter_m() * 0.99);
  // The cell-list check agrees with brute force exactly.
  const GapReport r = CheckGaps(p, c.Geometry().BoundaryPlanes());
  EXPECT_EQ(r.min_pair_gap_m, g.pair);
  EXPECT_NEAR(r.min_plane_gap_m, g.plane, 1e-15);
  EXPECT_EQ(r.overlapping_pairs, 0);
  EXPECT_EQ(r.plane_violations, 0);
  EXPECT_EQ(p.min_gap_m, std::min(r.min_pair_gap_m, r.min_plane_gap_m));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, PackingPorosity,
    ::testing::Values(PorosityCase{40, 0.45, 0.1, 3}, PorosityCase{60, 0.45, 0.1, 3},
                      PorosityCase{90, 0.45, 0.1, 3}, PorosityCase{40, 0.55, 0.1, 3},
                      PorosityCase{90, 0.55, 0.1, 3},
                      // n0 = 0.40 needs h0/D >= 15 (the paper's D/h0 <= 0.067).
                      PorosityCase{60, 0.40, 0.065, 2}, PorosityCase{90, 0.40, 0.065, 2}),
    [](const ::testing::TestParamInfo<PorosityCase>& param_info) {
      return "alpha" + std::to_string(static_cast<int>(param_info.param.alpha0)) + "_n0_" +
             std::to_string(static_cast<int>(std::lround(param_info.param.n0 * 100)));
    });

TEST(Packing, DiametersUniformOnTheRange) {
  const SceneConfig c = Case(60, 0.45);
  const Packing p = GeneratePacking(c);
  const double dmin = c.MinDiameter_m(), dmax = c.MaxDiameter_m();
  double sum = 0;
  int below_mid = 0;
  int quarter[4] = {0, 0, 0, 0};
  for (const double r : p.radius_m) {
    const double d = 2 * r;
    EXPECT_GE(d, dmin);
    EXPECT_LE(d, dmax);
    sum += d;
    if (d < 0.5 * (dmin + dmax)) ++below_mid;
    ++quarter[std::min(3, static_cast<int>(4 * (d - dmin) / (dmax - dmin)))];
  }
  const double n = static_cast<double>(p.size());
  EXPECT_NEAR(sum / n, c.D_m, 0.03 * c.D_m);
  EXPECT_NEAR(below_mid / n, 0.5, 0.03);
  for (const int q : quarter) EXPECT_NEAR(q / n, 0.25, 0.03);
  // The extreme diameters come close to both ends (stratified draw).
  const auto [lo, hi] = std::minmax_element(p.radius_m.begin(), p.radius_m.end());
  EXPECT_LT(2 * *lo, dmin + 0.01 * (dmax - dmin));
  EXPECT_GT(2 * *hi, dmax - 0.01 * (dmax - dmin));
}

TEST(Packing, CentresInsideThePrism) {
  const SceneConfig c = Case(40, 0.45);
  const Packing p = GeneratePacking(c);
  const double t = std::tan(40 * std::numbers::pi / 180.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_GE(p.x_m[i], -c.L_m);
    EXPECT_LE(p.x_m[i], -p.z_m[i] / t);
    EXPECT_GE(p.z_m[i], 0.0);
    EXPECT_LE(p.z_m[i], c.h0_m);
    EXPECT_GE(p.y_m[i], 0.0);
    EXPECT_LE(p.y_m[i], 0.8);
  }
}

bool BitwiseEqual(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(Packing, SameSeedSamePackingBitwise) {
  const SceneConfig c = Case(60, 0.45);
  const Packing a = GeneratePacking(c);
  const Packing b = GeneratePacking(c);
  EXPECT_TRUE(BitwiseEqual(a.x_m, b.x_m));
  EXPECT_TRUE(BitwiseEqual(a.y_m, b.y_m));
  EXPECT_TRUE(BitwiseEqual(a.z_m, b.z_m));
  EXPECT_TRUE(BitwiseEqual(a.radius_m, b.radius_m));
  EXPECT_EQ(a.iterations, b.iterations);
}

TEST(Packing, DifferentSeedsDifferentPackings) {
  SceneConfig c = Case(60, 0.45);
  const Packing a = GeneratePacking(c);
  c.seed = 8;
  const Packing b = GeneratePacking(c);
  ASSERT_EQ(a.size(), b.size());  // the count depends on the geometry only
  std::size_t same_x = 0, same_r = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    same_x += a.x_m[i] == b.x_m[i];
    same_r += a.radius_m[i] == b.radius_m[i];
  }
  EXPECT_EQ(same_x, 0u);
  EXPECT_EQ(same_r, 0u);
  EXPECT_NEAR(a.porosity, b.porosity, 1e-12);
}

TEST(Packing, ConfinedVariantFillsTheSamePrism) {
  SceneConfig c = Case(90, 0.45);
  c.confined = true;
  const Packing p = GeneratePacking(c);
  EXPECT_NEAR(p.porosity, 0.45, 1e-12);
  EXPECT_DOUBLE_EQ(p.prism_volume_m3, 3.0 * 1.0 * 0.8);
  const BruteGaps g = Brute(p, c);
  EXPECT_GE(g.pair, 0.0);
  EXPECT_GE(g.plane, 0.0);  // includes the lid plane z = h0
  EXPECT_EQ(c.Geometry().Walls(c.confined).back().name, "lid");
}

TEST(CheckGaps, FindsAPlantedOverlap) {
  const SceneConfig c = Case(90, 0.55);
  Packing p = GeneratePacking(c);
  // Move grain 1 halfway into grain 0, and grain 2 through the base.
  p.x_m[1] = p.x_m[0] + 0.5 * (p.radius_m[0] + p.radius_m[1]);
  p.y_m[1] = p.y_m[0];
  p.z_m[1] = p.z_m[0];
  p.z_m[2] = 0.5 * p.radius_m[2];
  const GapReport r = CheckGaps(p, c.Geometry().BoundaryPlanes());
  EXPECT_GE(r.overlapping_pairs, 1);
  EXPECT_NEAR(r.min_pair_gap_m, Brute(p, c).pair, 1e-15);
  EXPECT_LE(r.min_pair_gap_m, -0.5 * (p.radius_m[0] + p.radius_m[1]) + 1e-12);
  EXPECT_GE(r.plane_violations, 1);
  EXPECT_NEAR(r.min_plane_gap_m, std::min(-0.5 * p.radius_m[2], Brute(p, c).plane), 1e-15);
}

TEST(Packing, GivesUpWithAClearErrorWhenJammed) {
  // Ten iterations cannot remove the insertion overlaps.
  SceneConfig c = Case(60, 0.45, 0.2);
  PackingOptions o;
  o.max_iterations = 10;
  try {
    GeneratePacking(c, o);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("packing: overlaps remain at n0 = 0.45 after 10 iterations"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace impactfit::scene

namespace impactfit::scene {
namespace {

TEST(CheckGaps, SparseCloudUsesABoundedGridAndStaysExact) {
  // Three grains spread over a kilometre: the grid is capped, the pair
  // (0, 1) that overlaps by 0.05 m is still found.
  Packing p;
  p.x_m = {0.0, 0.15, 1000.0};
  p.y_m = {0.0, 0.0, 500.0};
  p.z_m = {0.0, 0.0, 800.0};
  p.radius_m = {0.1, 0.1, 0.1};
  const GapReport r = CheckGaps(p, {});
  EXPECT_EQ(r.overlapping_pairs, 1);
  EXPECT_NEAR(r.min_pair_gap_m, -0.05, 1e-15);
  EXPECT_EQ(r.plane_violations, 0);
}

}  // namespace
}  // namespace impactfit::scene

namespace impactfit::scene {
namespace {

// Solid fraction of the grains whose centres lie in x in [x0, x1) (whole
// grain volumes, so the edges add noise of order D/(x1 - x0)).
double SlabPorosity(const Packing& p, double x0, double x1, double cross_section_m2) {
  double v = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.x_m[i] >= x0 && p.x_m[i] < x1)
      v += 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius_m[i], 3);
  return 1.0 - v / ((x1 - x0) * cross_section_m2);
}

TEST(Packing, PorosityIsUniformAlongTheMassApartFromWallLayers) {
  // Vertical front, L = 3 m: three 1 m slabs. The end slabs each hold the
  // loose layer along one boundary plane (back x = -L, front x = 0), so they
  // are looser than the interior slab but alike. Measured (seed 1): 0.459,
  // 0.430, 0.461. The prism average is n0 by construction, so the interior
  // of a small prism is denser than n0 (see the report: n0 is the prism
  // average, as docs/model.md §2.1 defines it).
  SceneConfig c;
  c.h0_m = 1;
  c.alpha0_deg = 90;
  c.L_m = 3;
  c.n0 = 0.45;
  c.D_m = 0.1;
  const Packing p = GeneratePacking(c);
  const double area = 1.0 * 0.8;
  const double back = SlabPorosity(p, -3, -2, area);
  const double middle = SlabPorosity(p, -2, -1, area);
  const double front = SlabPorosity(p, -1, 0, area);
  EXPECT_NEAR(back, front, 0.015);
  EXPECT_LT(middle, std::min(back, front));
  EXPECT_GT(middle, std::max(back, front) - 0.05);
  // The three slabs average back to the target (whole prism, exact).
  EXPECT_NEAR((back + middle + front) / 3, 0.45, 1e-12);
  // Lower and upper halves by centre height.
  double lower = 0, upper = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    (p.z_m[i] < 0.5 ? lower : upper) += std::pow(p.radius_m[i], 3);
  EXPECT_NEAR(lower / upper, 1.0, 0.05);
}

}  // namespace
}  // namespace impactfit::scene
