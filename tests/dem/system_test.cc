// Many-grain properties: energy audit of a settling packing, invariance
// under translation, bitwise independence of the thread count, the guard
// rail, and the probes delivered to a RecordSink.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "impactfit/dem/engine.h"
#include "impactfit/dem/packing.h"

namespace impactfit::dem {
namespace {

struct Scene {
  EngineConfig config;
  std::vector<ParticleInit> grains;
  std::vector<Wall> walls;
};

// A loose random packing (seeded) in a 1.2 m box with a rough base, rough
// sides and a lid far above, released from rest under gravity.
Scene SettlingScene(double porosity, std::uint64_t seed, double box_m = 1.2) {
  BoxPackingConfig pc;
  pc.max_corner_m = {box_m, box_m, box_m};
  pc.porosity = porosity;
  pc.seed = seed;
  const Packing p = PackBox(pc);
  Scene s;
  s.config.time_step_safety = 0.1;
  s.config.threads = 1;  // thread counts are the subject of one test only
  for (std::size_t i = 0; i < p.radii_m.size(); ++i) {
    s.grains.push_back({p.centres_m[i], {0.0, 0.0, 0.0}, p.radii_m[i]});
  }
  s.walls = {PlaneWall("base", {0, 0, 0}, {0, 0, 1}, 0.3),
             PlaneWall("x0", {0, 0, 0}, {1, 0, 0}, 0.3),
             PlaneWall("x1", {box_m, 0, 0}, {-1, 0, 0}, 0.3),
             PlaneWall("y0", {0, 0, 0}, {0, 1, 0}, 0.0),
             PlaneWall("y1", {0, box_m, 0}, {0, -1, 0}, 0.0),
             PlaneWall("lid", {0, 0, 3.0 * box_m}, {0, 0, -1}, 0.0)};
  return s;
}

TEST(SystemTest, SettlingPackingClosesItsEnergyAudit) {
  Scene s = SettlingScene(0.6, 7);
  Engine e(s.config, s.grains, s.walls);
  StopRules rules;
  rules.end_time_s = 0.8;
  const RunSummary summary = e.Run(rules, nullptr);
  ASSERT_EQ(summary.reason, StopReason::kTimeLimit) << summary.message;
  const EnergyAudit& a = e.energy();
  // The grains fell and hit each other: gravity worked, friction dissipated.
  ASSERT_GT(a.gravity_work_J, 100.0);
  EXPECT_GT(a.friction_dissipated_J, 0.05 * a.gravity_work_J);
  EXPECT_GT(e.contacts_per_particle(), 1.0);
  EXPECT_LT(std::abs(a.closure_error_J), 0.01 * a.gravity_work_J)
      << "kinetic " << a.kinetic_J << " elastic " << a.elastic_J << " friction "
      << a.friction_dissipated_J << " gravity work " << a.gravity_work_J;
}

TEST(SystemTest, TranslatingTheSceneChangesNothing) {
  Scene a = SettlingScene(0.6, 11);
  Scene b = a;
  const Vec3 shift{13.75, -5.25, 101.5};  // exact binary fractions
  for (auto& g : b.grains) g.position_m += shift;
  for (auto& w : b.walls) w.point_m += shift;
  b.config.gravity_m_per_s2 = a.config.gravity_m_per_s2;
  Engine ea(a.config, a.grains, a.walls), eb(b.config, b.grains, b.walls);
  ASSERT_TRUE(ea.Advance(1500).ok);
  ASSERT_TRUE(eb.Advance(1500).ok);
  double worst = 0.0;
  for (std::size_t i = 0; i < ea.size(); ++i) {
    worst = std::max(worst, Norm(eb.position(i) - shift - ea.position(i)));
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(ea.contacts(), 0);
  EXPECT_EQ(ea.contacts(), eb.contacts());
  EXPECT_NEAR(eb.energy().kinetic_J, ea.energy().kinetic_J, 1e-9 * ea.energy().kinetic_J);
  EXPECT_NEAR(eb.energy().elastic_J, ea.energy().elastic_J, 1e-6 * ea.energy().elastic_J);
  const Vec3 fa = ea.wall_force_N(0), fb = eb.wall_force_N(0);
  EXPECT_NEAR(fb.z, fa.z, 1e-6 * std::abs(fa.z) + 1e-9);
}

// The tangential springs must survive neighbour-list rebuilds and particle
// reorders: many rebuilds with a reorder at each (tiny skin) and almost none
// (large skin, no reorder) give the same motion up to rounding. Losing the
// history at a rebuild would change the friction forces at order one. The
// comparison stops at 4000 steps: rounding differences (the pair order
// differs) grow chaotically, ~1e3 per 2000 steps once the grains collide
// (measured: 5e-15 m at step 4000, 1e-11 m at 6000, 5e-6 m at 9000).
TEST(SystemTest, ContactHistorySurvivesRebuildsAndReorders) {
  Scene a = SettlingScene(0.6, 13);
  a.config.skin_m = 0.002;
  a.config.reorder_every_rebuilds = 1;
  Scene b = SettlingScene(0.6, 13);
  b.config.skin_m = 0.2;
  b.config.reorder_every_rebuilds = 0;
  Engine ea(a.config, a.grains, a.walls), eb(b.config, b.grains, b.walls);
  ASSERT_TRUE(ea.Advance(4000).ok);
  ASSERT_TRUE(eb.Advance(4000).ok);
  EXPECT_GT(ea.neighbour_rebuilds(), 30);
  EXPECT_GT(ea.reorders(), 30);
  EXPECT_LT(eb.neighbour_rebuilds(), 5);
  EXPECT_GT(ea.contacts(), 30);
  ASSERT_GT(ea.energy().friction_dissipated_J, 100.0);  // 138 J: sliding contacts
  EXPECT_NEAR(ea.energy().friction_dissipated_J, eb.energy().friction_dissipated_J,
              1e-9 * eb.energy().friction_dissipated_J);
  double worst = 0.0;
  for (std::size_t i = 0; i < ea.size(); ++i) {
    worst = std::max(worst, Norm(ea.position(i) - eb.position(i)));
  }
  EXPECT_LT(worst, 1e-9);
}

// Stated in engine.h: results are bitwise identical for any thread count.
// The candidate scan runs in single precision with a widened cut-off: every
// pair closer than r_i + r_j + skin must still be listed, here pairs 0.1 um
// inside the cut-off, spread over 120 m far from the origin (where a float
// carries ~4 um of rounding).
TEST(SystemTest, NeighbourListHoldsEveryPairJustInsideTheCutOff) {
  EngineConfig config;
  config.threads = 1;
  const double skin = config.skin_m;
  std::vector<ParticleInit> grains;
  std::size_t pairs = 0;
  const Vec3 origin{5000.0, -3000.0, 200.0};
  for (int a = 0; a < 40; ++a) {
    for (int b = 0; b < 3; ++b) {
      // Pairs 3 m apart (isolated), radii varying, axis varying.
      const double r1 = 0.05 + 0.01 * (a % 7), r2 = 0.06 + 0.013 * (b + a % 3);
      const double gap = r1 + r2 + skin - 1e-7;
      const Vec3 c = origin + Vec3{3.0 * a, 3.0 * b, 1.5 * (a % 2)};
      const double t = 0.37 * a + 1.1 * b;
      const Vec3 axis{std::cos(t) * 0.6, std::sin(t) * 0.6, 0.8};
      grains.push_back({c, {0.0, 0.0, 0.0}, r1});
      grains.push_back({c + gap * axis, {0.0, 0.0, 0.0}, r2});
      ++pairs;
    }
  }
  Engine e(config, grains, {});
  EXPECT_EQ(e.neighbour_pairs(), pairs);
}

TEST(SystemTest, ResultsAreBitwiseIdenticalForAnyThreadCount) {
  Scene s = SettlingScene(0.5, 3, 2.0);
  s.config.reorder_every_rebuilds = 1;
  s.config.time_step_safety = 0.2;
  s.config.skin_m = 0.006;  // frequent rebuilds and reorders
  ASSERT_GT(s.grains.size(), 5 * Engine::kBlockSize);
  // Throw the packing sideways so that neighbour lists are rebuilt and the
  // grains reordered several times.
  for (auto& g : s.grains) g.velocity_m_per_s = {3.0, 0.0, -1.0};
  std::vector<std::vector<Vec3>> finals;
  std::vector<double> energies;
  for (int threads : {1, 2, 3}) {
    s.config.threads = threads;
    Engine e(s.config, s.grains, s.walls);
    ASSERT_TRUE(e.Advance(200).ok);
    EXPECT_GT(e.neighbour_rebuilds(), 3);
    EXPECT_GT(e.reorders(), 3);
    // Enough listed pairs for the team's out-of-place reorder (Rebuild:
    // at least 2 per grain), so that with 2 and 3 threads it is that path
    // which runs, against the in-place one of 1 thread.
    EXPECT_GE(e.neighbour_pairs(), 2 * e.size());
    std::vector<Vec3> x(e.size());
    for (std::size_t i = 0; i < e.size(); ++i) x[i] = e.position(i);
    finals.push_back(x);
    energies.push_back(e.energy().closure_error_J);
  }
  for (std::size_t t = 1; t < finals.size(); ++t) {
    EXPECT_EQ(std::memcmp(finals[t].data(), finals[0].data(), finals[0].size() * sizeof(Vec3)), 0)
        << "thread count #" << t;
    EXPECT_EQ(energies[t], energies[0]);
  }
}

TEST(SystemTest, VectorPairSelectionGivesTheScalarBits) {
  // The AVX-512 overlap test (avx512_kernels.cc) against the scalar loop, with
  // contacts closing and opening (the packing thrown sideways into a wall),
  // rebuilds and reorders, on 1 and 2 threads; with it the AVX-512
  // integration and per-grain energy sums against the flat SIMD loop and
  // the scalar sums (kinetic and gravitational energy, the skin test's
  // largest displacement through the rebuild count; a grain count that is
  // not a multiple of 8, so the last grains run the one-at-a-time tail). On
  // a CPU without AVX-512 both runs take the scalar path (recorded as a
  // property).
  Scene s = SettlingScene(0.5, 3, 2.0);
  if (s.grains.size() % 8 == 0) s.grains.pop_back();
  s.config.reorder_every_rebuilds = 1;
  s.config.time_step_safety = 0.2;
  s.config.skin_m = 0.006;
  // Every velocity component non-zero, so that each enters the sums (a
  // mixed-up component shows in the energies; a mere reordering of one
  // grain's three terms usually vanishes in the rounding of the total).
  for (auto& g : s.grains) g.velocity_m_per_s = {3.0, 0.37, -1.1};
  for (int threads : {1, 2}) {
    s.config.threads = threads;
    std::vector<std::vector<Vec3>> finals;
    std::vector<double> energies, kinetic, gravitational;
    std::vector<std::int64_t> contacts, rebuilds;
    for (bool vector : {true, false}) {
      s.config.vector_pair_selection = vector;
      Engine e(s.config, s.grains, s.walls);
      if (vector) {
        ::testing::Test::RecordProperty("avx512_selection", e.vector_pair_selection() ? 1 : 0);
      } else {
        EXPECT_FALSE(e.vector_pair_selection());
      }
      ASSERT_TRUE(e.Advance(200).ok);
      EXPECT_GT(e.neighbour_rebuilds(), 3);
      std::vector<Vec3> x(e.size());
      for (std::size_t i = 0; i < e.size(); ++i) x[i] = e.position(i);
      finals.push_back(x);
      energies.push_back(e.energy().friction_dissipated_J);
      kinetic.push_back(e.energy().kinetic_J);
      gravitational.push_back(e.energy().gravitational_J);
      contacts.push_back(e.contacts());
      rebuilds.push_back(e.neighbour_rebuilds());
    }
    EXPECT_GT(contacts[0], 0);
    EXPECT_GT(kinetic[0], 0.0);
    EXPECT_EQ(kinetic[1], kinetic[0]);
    EXPECT_EQ(gravitational[1], gravitational[0]);
    EXPECT_EQ(rebuilds[1], rebuilds[0]);
    EXPECT_GT(energies[0], 0.0);  // contacts slid (and opened, losing their spring energy)
    EXPECT_EQ(std::memcmp(finals[1].data(), finals[0].data(), finals[0].size() * sizeof(Vec3)), 0)
        << threads << " thread(s)";
    EXPECT_EQ(energies[1], energies[0]);
    EXPECT_EQ(contacts[1], contacts[0]);
  }
}

TEST(SystemTest, FusedPassesGiveTheTwoPassBits) {
  // The fused pair pass and gather (each block gathered as soon as the pair
  // blocks it depends on are done, the rest after the barrier) against the
  // two passes with a barrier between, on 1 to 3 threads: several blocks
  // (a few thousand grains), contacts closing and opening (the packing
  // thrown sideways into a wall), rebuilds and reorders.
  Scene s = SettlingScene(0.5, 5, 2.0);
  s.config.reorder_every_rebuilds = 2;
  s.config.time_step_safety = 0.2;
  s.config.skin_m = 0.006;
  for (auto& g : s.grains) g.velocity_m_per_s = {3.0, 0.37, -1.1};
  ASSERT_GT(s.grains.size(), 4 * Engine::kBlockSize);
  for (int threads : {1, 2, 3}) {
    s.config.threads = threads;
    std::vector<std::vector<Vec3>> finals;
    std::vector<double> kinetic, friction;
    std::vector<std::int64_t> contacts;
    for (bool fused : {true, false}) {
      s.config.fused_passes = fused;
      Engine e(s.config, s.grains, s.walls);
      ASSERT_TRUE(e.Advance(200).ok);
      EXPECT_GT(e.neighbour_rebuilds(), 3);
      std::vector<Vec3> x(e.size());
      for (std::size_t i = 0; i < e.size(); ++i) x[i] = e.position(i);
      finals.push_back(x);
      kinetic.push_back(e.energy().kinetic_J);
      friction.push_back(e.energy().friction_dissipated_J);
      contacts.push_back(e.contacts());
    }
    EXPECT_GT(contacts[0], 0);
    EXPECT_GT(friction[0], 0.0);
    EXPECT_EQ(std::memcmp(finals[1].data(), finals[0].data(), finals[0].size() * sizeof(Vec3)), 0)
        << threads << " thread(s)";
    EXPECT_EQ(kinetic[1], kinetic[0]);
    EXPECT_EQ(friction[1], friction[0]);
    EXPECT_EQ(contacts[1], contacts[0]);
  }
}

TEST(SystemTest, PairPreTestKeepsEveryPairAtTheThreshold) {
  // The AVX-512 pair pass pre-tests in single precision with a widened cut
  // (avx512_kernels.cc, SelectCandidatesAvx512); a pair it wrongly dropped would lose
  // its force. Grains set within 1e-11 m of touching (either side), far from
  // the origin (|x| ~ 300 m, where a float's ulp is 3e-5 m), must give the
  // scalar path's forces bit for bit: the same pairs in contact, the same
  // sums. Each of the pre-test's ways to load the owners' data: a jittered
  // cubic lattice (3 pairs per owner: the 16 pairs of a window come from
  // fewer than 8 consecutive owners), a triangle strip (2 pairs per owner:
  // 7-8 owners) and a chain (1 pair per owner: 15-16 owners), and sparse
  // pairs 0.7 m apart (a window's owners span more than 16 slots: the gather
  // fallback).
  EngineConfig config;
  config.threads = 1;
  config.gravity_m_per_s2 = {0.0, 0.0, 0.0};
  config.skin_m = 0.01;
  std::vector<ParticleInit> grains;
  const Vec3 origin{300.0, -250.0, 200.0};
  int k = 0;
  for (int a = 0; a < 8; ++a) {
    for (int b = 0; b < 8; ++b) {
      for (int c = 0; c < 8; ++c, ++k) {
        const Vec3 jitter{1e-12 * (k % 5 - 2), 1e-12 * (k % 7 - 3), 1e-12 * (k % 3 - 1)};
        grains.push_back({origin + Vec3{-2.0 - 0.1 * a, 0.1 * b, 0.1 * c} + jitter, {0.0, 0.0, 0.0}, 0.05});
      }
    }
  }
  for (int row = 0; row < 40; ++row) {
    for (int col = 0; col < 12; ++col, ++k) {
      const double ri = 0.05 + 0.001 * (k % 7), rj = 0.04 + 0.0013 * (k % 5);
      const double d = ri + rj + 1e-12 * (k % 17 - 8);  // gaps -8e-12 to +8e-12 m
      const double ang = 0.37 * k;
      const Vec3 dir{std::cos(ang) * 0.6, std::sin(ang) * 0.6, 0.8};
      const Vec3 x = origin + Vec3{0.7 * col, 0.7 * row, 0.0};
      grains.push_back({x, {0.0, 0.0, 0.0}, ri});
      grains.push_back({x + (d / Norm(dir)) * dir, {0.0, 0.0, 0.0}, rj});
    }
  }
  // Triangle strip along x: grain q touches q + 1 and q + 2 (all 0.1 m
  // apart, +-1e-11 m), not q + 3 (0.173 m).
  for (int q = 0; q < 64; ++q, ++k) {
    const double jx = 1e-12 * (k % 11 - 5), jy = 1e-12 * (k % 13 - 6);
    grains.push_back({origin + Vec3{0.05 * q + jx, (q % 2) * 0.05 * std::sqrt(3.0) + jy, 5.0},
                      {0.0, 0.0, 0.0}, 0.05});
  }
  // Chain along a slanted line: grain q touches q + 1 only (gaps -8e-12 to
  // +8e-12 m).
  {
    const Vec3 dir = (1.0 / std::sqrt(1.0 + 0.09 + 0.04)) * Vec3{1.0, 0.3, 0.2};
    double s_along = 0.0;
    for (int q = 0; q < 48; ++q, ++k) {
      grains.push_back({origin + Vec3{0.0, 3.0, 5.0} + s_along * dir, {0.0, 0.0, 0.0}, 0.05});
      s_along += 0.1 + 1e-12 * (k % 17 - 8);
    }
  }
  std::vector<std::vector<Vec3>> forces;
  std::vector<std::int64_t> contacts;
  for (bool vector : {true, false}) {
    config.vector_pair_selection = vector;
    Engine e(config, grains, {});
    if (vector) ::testing::Test::RecordProperty("avx512_selection", e.vector_pair_selection() ? 1 : 0);
    ASSERT_TRUE(e.Advance(1).ok);
    std::vector<Vec3> f(e.size());
    for (std::size_t i = 0; i < e.size(); ++i) f[i] = e.force(i);
    forces.push_back(f);
    contacts.push_back(e.contacts());
  }
  // Of the lattice's 1,344 neighbour pairs, the strip's 125, the chain's 47
  // and the 480 sparse pairs, a good share starts overlapping and a good
  // share not.
  EXPECT_GT(contacts[1], 300);
  EXPECT_LT(contacts[1], 1500);
  EXPECT_EQ(contacts[0], contacts[1]);
  EXPECT_EQ(std::memcmp(forces[0].data(), forces[1].data(), forces[0].size() * sizeof(Vec3)), 0);
}

TEST(SystemTest, BlowUpGuardFiresOnATooLargeTimeStep) {
  Scene s = SettlingScene(0.5, 5);
  for (auto& g : s.grains) g.velocity_m_per_s = {0.0, 0.0, -5.0};
  s.config.time_step_safety = 3.0;  // ~0.7 steps per contact
  Engine e(s.config, s.grains, s.walls);
  StopRules rules;
  rules.end_time_s = 1.0;
  const RunSummary summary = e.Run(rules, nullptr);
  ASSERT_EQ(summary.reason, StopReason::kBlowUp);
  EXPECT_NE(summary.message.find("DEM blow-up at step "), std::string::npos) << summary.message;
  EXPECT_NE(summary.message.find("particle "), std::string::npos);
  EXPECT_NE(summary.message.find("the time step is too large"), std::string::npos);
  EXPECT_LT(summary.steps, 200);
  // Later calls report the same failure instead of computing on garbage.
  const StepStatus again = e.Advance(1);
  EXPECT_FALSE(again.ok);
  EXPECT_EQ(again.message, summary.message);
}

class Recorder : public RecordSink {
 public:
  void OnSample(const Sample& s) override { samples.push_back(s); }
  std::vector<Sample> samples;
};

const ProbeReading* Find(const Sample& s, const std::string& name) {
  for (const auto& r : s.readings) {
    if (r.name == name) return &r;
  }
  return nullptr;
}

// Three grains against an obstacle: A (z = 0.3) and B (z = 0.5) touch each
// other and the obstacle; C (z = 1.5) touches only the obstacle, like an
// airborne grain. No gravity, at rest, tiny overlaps; nothing holds the
// grains, so they drift apart: the output interval is one step and the first
// sample (t = 0) holds the initial forces.
TEST(SystemTest, ProbesReportWallForcesContactHeightAndCoordination) {
  EngineConfig c;
  c.gravity_m_per_s2 = {0, 0, 0};
  c.output_interval_s = 1e-9;
  c.probes.contact_heights.push_back({"h", "obstacle"});
  c.probes.coordination.push_back({"z_ab", {-0.1, 0.0, 0.4}, 0.15});
  const double r = 0.1, d = 1e-5;  // overlap with the wall
  std::vector<ParticleInit> p = {{{-(r - d), 0, 0.3}, {0, 0, 0}, r},
                                 {{-(r - d), 0, 0.3 + 2 * r - 2 * d}, {0, 0, 0}, r},
                                 {{-(r - d), 0, 1.5}, {0, 0, 0}, r}};
  std::vector<Wall> w = {RectangleWall("obstacle", {0, 0, 0}, {-1, 0, 0}, {0, 0, 1}, 0.0, 9.0,
                                       -1.0, 1.0, 0.6)};
  Engine e(c, p, w);
  Recorder rec;
  StopRules rules;
  rules.end_time_s = 5.5 * e.time_step_s();
  const RunSummary summary = e.Run(rules, &rec);
  ASSERT_EQ(summary.reason, StopReason::kTimeLimit);
  ASSERT_EQ(rec.samples.size(), 5u);
  EXPECT_EQ(summary.samples, 5);
  const Sample& s = rec.samples[0];
  EXPECT_EQ(s.steps_averaged, 1);
  EXPECT_DOUBLE_EQ(s.interval_s, e.time_step_s());
  // Each grain pushes the obstacle with k*d, k = (kn/D)*D/2 = 3e7 N/m.
  const ProbeReading* f = Find(s, "obstacle.force");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->components, 3);
  EXPECT_NEAR(f->value[0], 3.0 * 3e7 * d, 1e-6 * 3e7 * d);
  // Highest contact point of a grain that also touches a grain: B, at its
  // centre height (the wall is vertical); C is excluded.
  const ProbeReading* h = Find(s, "h");
  ASSERT_NE(h, nullptr);
  EXPECT_NEAR(h->value[0], 0.3 + 2 * r - 2 * d, 1e-9);
  // A and B in the sphere, each with 2 contacts (each other and the wall).
  const ProbeReading* z = Find(s, "z_ab");
  ASSERT_NE(z, nullptr);
  EXPECT_DOUBLE_EQ(z->value[0], 2.0);
  EXPECT_NEAR(s.contacts_per_particle, 4.0 / 3.0, 1e-12);
  ASSERT_NE(Find(s, "kinetic_energy"), nullptr);
}

// The scene's time step (it does not depend on the output interval).
double TimeStep(const Scene& s) { return Engine(s.config, s.grains, s.walls).time_step_s(); }

// Run keeps one thread team for all its steps and does its bookkeeping on
// one thread between them: the samples do not depend on the thread count
// either, and a sink's exception leaves Run as an exception.
TEST(SystemTest, RunGivesTheSameSamplesForAnyThreadCount) {
  Scene s = SettlingScene(0.5, 5, 2.0);
  s.config.time_step_safety = 0.2;
  s.config.skin_m = 0.006;
  s.config.reorder_every_rebuilds = 2;
  ASSERT_GT(s.grains.size(), 4 * Engine::kBlockSize);
  for (auto& g : s.grains) g.velocity_m_per_s = {2.0, 0.0, -1.0};
  std::vector<std::vector<Sample>> runs;
  for (int threads : {1, 2}) {
    s.config.threads = threads;
    s.config.output_interval_s = 20.5 * TimeStep(s);
    Engine f(s.config, s.grains, s.walls);
    Recorder rec;
    StopRules rules;
    rules.end_time_s = 300.0 * f.time_step_s();
    const RunSummary summary = f.Run(rules, &rec);
    ASSERT_EQ(summary.reason, StopReason::kTimeLimit);
    EXPECT_GT(summary.neighbour_rebuilds, 3);
    ASSERT_GE(rec.samples.size(), 10u);
    runs.push_back(rec.samples);
  }
  ASSERT_EQ(runs[1].size(), runs[0].size());
  for (std::size_t k = 0; k < runs[0].size(); ++k) {
    const Sample &a = runs[0][k], &b = runs[1][k];
    EXPECT_EQ(a.steps_averaged, b.steps_averaged);
    EXPECT_EQ(a.energy.kinetic_J, b.energy.kinetic_J) << "sample " << k;
    EXPECT_EQ(a.energy.elastic_J, b.energy.elastic_J) << "sample " << k;
    EXPECT_EQ(a.contacts_per_particle, b.contacts_per_particle) << "sample " << k;
    ASSERT_EQ(a.readings.size(), b.readings.size());
    for (std::size_t r = 0; r < a.readings.size(); ++r) {
      EXPECT_EQ(a.readings[r].value, b.readings[r].value) << a.readings[r].name;
    }
  }
}

class ThrowingSink : public RecordSink {
 public:
  void OnSample(const Sample&) override {
    if (++calls == 3) throw std::runtime_error("disk full");
  }
  int calls = 0;
};

TEST(SystemTest, ASinkExceptionLeavesRunOnAnyThreadCount) {
  for (int threads : {1, 2}) {
    Scene s = SettlingScene(0.6, 7);
    ASSERT_GT(s.grains.size(), Engine::kBlockSize);  // 2 blocks: a team of 2
    s.config.threads = threads;
    s.config.output_interval_s = 5.0 * TimeStep(s);
    Engine f(s.config, s.grains, s.walls);
    ThrowingSink sink;
    StopRules rules;
    rules.end_time_s = 100.0 * f.time_step_s();
    EXPECT_THROW(f.Run(rules, &sink), std::runtime_error) << threads << " threads";
    EXPECT_EQ(sink.calls, 3);
    // The engine stays usable: the team is gone, the state is a step's.
    EXPECT_TRUE(f.Advance(3).ok);
  }
}

// A sink that steps its own engine would re-enter the team's barrier:
// refused with an exception, on any thread count.
class ReenteringSink : public RecordSink {
 public:
  explicit ReenteringSink(Engine* e) : engine(e) {}
  void OnSample(const Sample&) override { engine->Advance(1); }
  Engine* engine;
};

TEST(SystemTest, SteppingFromInsideARunIsRefused) {
  for (int threads : {1, 2}) {
    Scene s = SettlingScene(0.6, 7);
    s.config.threads = threads;
    s.config.output_interval_s = 5.0 * TimeStep(s);
    Engine e(s.config, s.grains, s.walls);
    ReenteringSink sink(&e);
    StopRules rules;
    rules.end_time_s = 100.0 * e.time_step_s();
    EXPECT_THROW(e.Run(rules, &sink), std::logic_error) << threads << " threads";
    EXPECT_TRUE(e.Advance(2).ok);  // and the engine steps on afterwards
  }
}

}  // namespace
}  // namespace impactfit::dem
