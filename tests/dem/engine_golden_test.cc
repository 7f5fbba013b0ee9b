// The engine's bits, pinned: a small packed scene thrown sideways into a
// wall (contacts closing, sliding and opening; neighbour rebuilds and
// reorders) advanced 300 steps, then an FNV-1a hash of every grain's
// position and velocity (in id order) and of the energy audit's kinetic,
// gravitational and friction terms. Every execution path the engine offers
// -- 1 and 2 threads, the vector (AVX-512 where the CPU has it) and the
// scalar pair selection, fused and two-pass gather -- must give this one
// hash. A change that alters the results of every path alike fails here
// even though the path-against-path tests still pass.
//
// Regenerate (only for a change meant to alter the results, stated in its
// commit): build, run `build/tests/dem/engine_golden_test`, and take the
// hash the failure message prints. The hash holds for the optimised build
// of this project's flags on x86-64; the sanitizer build (-O1) is not
// compared (tests/dem/CMakeLists.txt).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "impactfit/dem/engine.h"
#include "impactfit/dem/packing.h"

namespace impactfit::dem {
namespace {

constexpr std::uint64_t kGoldenHash = 0x6edbc3ffb784425bull;

std::uint64_t Fnv1a(const void* data, std::size_t n, std::uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

std::uint64_t RunAndHash(int threads, bool vector, bool fused) {
  BoxPackingConfig pc;
  const double box = 1.6;
  pc.max_corner_m = {box, box, box};
  pc.porosity = 0.5;
  pc.seed = 7;
  const Packing p = PackBox(pc);
  EngineConfig config;
  config.time_step_safety = 0.2;
  config.skin_m = 0.006;
  config.reorder_every_rebuilds = 2;
  config.threads = threads;
  config.vector_pair_selection = vector;
  config.fused_passes = fused;
  std::vector<ParticleInit> grains;
  for (std::size_t i = 0; i < p.radii_m.size(); ++i)
    grains.push_back({p.centres_m[i], {3.0, 0.37, -1.1}, p.radii_m[i]});
  const std::vector<Wall> walls = {PlaneWall("base", {0, 0, 0}, {0, 0, 1}, 0.3),
                                   PlaneWall("x0", {0, 0, 0}, {1, 0, 0}, 0.3),
                                   PlaneWall("x1", {box, 0, 0}, {-1, 0, 0}, 0.6),
                                   PlaneWall("y0", {0, 0, 0}, {0, 1, 0}, 0.0),
                                   PlaneWall("y1", {0, box, 0}, {0, -1, 0}, 0.0)};
  Engine e(config, grains, walls);
  EXPECT_TRUE(e.Advance(300).ok);
  EXPECT_GT(e.neighbour_rebuilds(), 3);
  EXPECT_GT(e.contacts(), 0);
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < e.size(); ++i) {
    const Vec3 x = e.position(i), v = e.velocity(i);
    h = Fnv1a(&x, sizeof x, h);
    h = Fnv1a(&v, sizeof v, h);
  }
  const double energies[3] = {e.energy().kinetic_J, e.energy().gravitational_J,
                              e.energy().friction_dissipated_J};
  return Fnv1a(energies, sizeof energies, h);
}

TEST(EngineGolden, EveryPathGivesThePinnedBits) {
  for (int threads : {1, 2})
    for (bool vector : {true, false})
      for (bool fused : {true, false}) {
        const std::uint64_t h = RunAndHash(threads, vector, fused);
        EXPECT_EQ(h, kGoldenHash) << std::hex << "hash 0x" << h << " with " << std::dec << threads
                                  << " thread(s), vector " << vector << ", fused " << fused;
      }
}

}  // namespace
}  // namespace impactfit::dem
