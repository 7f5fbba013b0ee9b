// dem_bench: speed of the DEM engine on a polydisperse block hitting a wall.
//
// About 30,000 grains (D = 0.2 m mean, uniform diameters, Dmax/Dmin = 2.4,
// porosity 0.45, contact-free packing from dem::PackBox) fill a prism
// 28 m long, 6 m high in a channel 8D = 1.6 m wide with smooth lateral walls,
// a base (mu 0.3) and the obstacle x = 0, 0 <= z <= 9 m (mu 0.6). The front
// touches the obstacle at t = 0; every grain moves at 8 m/s towards it, with
// gravity. The program runs the same steps from the same state with each
// thread count and prints ns per particle-step (wall time / (grains x steps)),
// contacts per grain, bytes per grain, and whether the final states agree
// bit for bit.
//
// Usage: dem_bench [--steps S] [--late W] [--threads 1,2] [--length L_m]
//                  [--skin m] [--reorder k] [--stiffness-rule series|mean|constant]
//                  [--write-lammps FILE [--time]] [--trace K] [--scalar-selection]
//                  [--unfused]
// Times S steps from t = 0 and S steps from step W (0 or W <= S: skip).
//
// --stiffness-rule: the engine's contact stiffness rule (default series, the
//   engine's default); `constant` (k = (k/D)·D_mean for every contact) is the
//   law of LAMMPS's gran/hooke/history.
// --write-lammps FILE: writes the initial state as a LAMMPS data file
//   (atom_style sphere, units si) and, beside it, FILE.params: LAMMPS
//   `variable` commands with the time step, stiffnesses, frictions and wall
//   positions of this scene under the constant rule (bench/lammps/impact.in
//   includes it); then exits, unless --time is given too.
// --scalar-selection: the pair pass's scalar overlap test even on a CPU with
//   AVX-512 (EngineConfig::vector_pair_selection = false; the same bits).
// --unfused: the pair pass and the gather as two passes with a barrier
//   between (EngineConfig::fused_passes = false; the same bits), timed
//   separately in the phase table (fused, both are one phase).
// --trace K: instead of timing, runs S steps on 1 thread under the chosen rule
//   and prints every K steps the obstacle force and the kinetic energy, for
//   comparison with LAMMPS (bench/lammps/run.sh).
#include <time.h>

#include <charconv>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "impactfit/core/format.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/particle_export.h"
#include "impactfit/dem/engine.h"
#include "impactfit/dem/packing.h"

namespace {

using impactfit::FormatNumber;
using impactfit::dem::Engine;
using impactfit::dem::EngineConfig;
using impactfit::dem::ParticleInit;
using impactfit::dem::Vec3;
using impactfit::dem::Wall;

struct Options {
  long steps = 1000;
  long late = 4000;
  std::vector<int> threads{1, 2};
  double length_m = 28.0;
  double skin_m = 0.03;  // 0.15 D: fewer rebuilds than the engine's 0.02 m default
  int reorder = 4;
  impactfit::dem::StiffnessRule rule = impactfit::dem::StiffnessRule::kSeries;
  std::string write_lammps;  // data file to write ("" = none)
  bool time_too = false;     // with --write-lammps: time as well
  long trace_every = 0;      // > 0: print obstacle force and kinetic energy instead of timing
  bool scalar_selection = false;
  bool unfused = false;
};

constexpr const char* kUsage =
    "usage: dem_bench [--steps S] [--late W] [--threads 1,2] [--length L_m] [--skin m] "
    "[--reorder k] [--stiffness-rule series|mean|constant] [--write-lammps FILE [--time]] "
    "[--trace K] [--scalar-selection] [--unfused]";

std::string Ns(double seconds, double grains, long steps) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", seconds * 1e9 / (grains * static_cast<double>(steps)));
  return buf;
}

Options Parse(int argc, char** argv) {
  Options o;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto next = [&]() -> const char* {
      if (k + 1 >= argc) throw std::runtime_error("missing value after " + a);
      return argv[++k];
    };
    if (a == "--steps") {
      o.steps = std::atol(next());
    } else if (a == "--late") {
      o.late = std::atol(next());
    } else if (a == "--skin") {
      o.skin_m = std::atof(next());
    } else if (a == "--reorder") {
      o.reorder = std::atoi(next());
    } else if (a == "--length") {
      o.length_m = std::atof(next());
    } else if (a == "--stiffness-rule") {
      const std::string name = next();
      const auto rule = impactfit::dem::StiffnessRuleFromString(name);
      if (!rule) throw std::runtime_error("--stiffness-rule " + name + ": must be series, mean or constant");
      o.rule = *rule;
    } else if (a == "--write-lammps") {
      o.write_lammps = next();
    } else if (a == "--time") {
      o.time_too = true;
    } else if (a == "--scalar-selection") {
      o.scalar_selection = true;
    } else if (a == "--unfused") {
      o.unfused = true;
    } else if (a == "--trace") {
      o.trace_every = std::atol(next());
      if (o.trace_every < 1) throw std::runtime_error("--trace must be >= 1");
    } else if (a == "--threads") {
      o.threads.clear();
      std::string list = next();
      std::size_t pos = 0;
      while (pos < list.size()) {
        const std::size_t comma = list.find(',', pos);
        o.threads.push_back(std::atoi(list.substr(pos, comma - pos).c_str()));
        if (comma == std::string::npos) break;
        pos = comma + 1;
      }
    } else {
      throw std::runtime_error("unknown option " + a + " (" + kUsage + ")");
    }
  }
  if (o.steps < 1 || o.late < 0 || o.threads.empty() || !(o.length_m > 1.0)) {
    throw std::runtime_error("--steps must be >= 1, --late >= 0, --length > 1 m");
  }
  return o;
}

// "a+b+..": the number of blocks of each thread's range.
std::string Counts(const std::vector<std::size_t>& bounds) {
  std::string s;
  for (std::size_t t = 0; t + 1 < bounds.size(); ++t) {
    s += (t ? "+" : "") + std::to_string(bounds[t + 1] - bounds[t]);
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) noexcept {
  try {
    const Options opt = Parse(argc, argv);
    const double d_mean = 0.2, width = 8.0 * d_mean, height = 6.0, obstacle_height = 9.0;
    impactfit::dem::BoxPackingConfig pc;
    pc.min_corner_m = {-opt.length_m, 0.0, 0.0};
    pc.max_corner_m = {-1e-3, width, height};
    pc.min_diameter_m = 2.0 * d_mean / 3.4;
    pc.max_diameter_m = 4.8 * d_mean / 3.4;
    pc.porosity = 0.45;
    pc.seed = 20260101;
    const auto t0 = std::chrono::steady_clock::now();
    const impactfit::dem::Packing packing = impactfit::dem::PackBox(pc);
    const double pack_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::vector<ParticleInit> grains(packing.radii_m.size());
    for (std::size_t i = 0; i < grains.size(); ++i) {
      grains[i].position_m = packing.centres_m[i];
      grains[i].radius_m = packing.radii_m[i];
      grains[i].velocity_m_per_s = {8.0, 0.0, 0.0};
    }
    const std::vector<Wall> walls = {
        impactfit::dem::PlaneWall("base", {0, 0, 0}, {0, 0, 1}, 0.3),
        impactfit::dem::PlaneWall("side_y0", {0, 0, 0}, {0, 1, 0}, 0.0),
        impactfit::dem::PlaneWall("side_yb", {0, width, 0}, {0, -1, 0}, 0.0),
        impactfit::dem::RectangleWall("obstacle", {0, 0, 0}, {-1, 0, 0}, {0, 0, 1}, 0.0,
                                      obstacle_height, 0.0, width, 0.6)};
    std::printf("packing: %zu grains, porosity %.4f, %d sweeps, %.2f s, min gap %.3g m\n",
                grains.size(), packing.porosity, packing.sweeps, pack_s, packing.min_gap_m);
    std::printf("command: dem_bench --steps %ld --late %ld --length %g --skin %g --reorder %d "
                "--stiffness-rule %s\n",
                opt.steps, opt.late, opt.length_m, opt.skin_m, opt.reorder,
                std::string(impactfit::dem::ToString(opt.rule)).c_str());
    auto make_config = [&](int threads, impactfit::dem::StiffnessRule rule) {
      EngineConfig cfg;
      cfg.threads = threads;
      cfg.time_step_safety = 0.2;
      cfg.skin_m = opt.skin_m;
      cfg.reorder_every_rebuilds = opt.reorder;
      cfg.material.stiffness_rule = rule;
      cfg.vector_pair_selection = !opt.scalar_selection;
      cfg.fused_passes = !opt.unfused;
      return cfg;
    };
    if (!opt.write_lammps.empty()) {
      // The LAMMPS scene is the constant rule's: gran/hooke/history has one
      // kn and one kt for every contact, grain-grain and grain-wall.
      const EngineConfig cfg = make_config(1, impactfit::dem::StiffnessRule::kConstant);
      const Engine probe(cfg, grains, walls);
      const auto& m = cfg.material;
      const double kn = m.normal_stiffness_per_diameter_Pa * probe.mean_diameter_m();
      const double kt = m.shear_stiffness_per_diameter_Pa * probe.mean_diameter_m();
      impactfit::data::ParticleRows rows;
      for (const ParticleInit& g : grains) {
        rows.positions_m.push_back({g.position_m.x, g.position_m.y, g.position_m.z});
        rows.radii_m.push_back(g.radius_m);
        rows.velocities_m_per_s.push_back(
            {g.velocity_m_per_s.x, g.velocity_m_per_s.y, g.velocity_m_per_s.z});
      }
      // Fixed LAMMPS boundaries: the box only has to hold the grain centres
      // for the steps run (walls are fix wall/gran planes inside it).
      impactfit::data::LammpsBox box;
      box.lo_m = {-opt.length_m - 0.5, -0.05, -0.05};
      box.hi_m = {0.5, width + 0.05, 2.0 * height};
      impactfit::data::WriteLammpsData(opt.write_lammps, rows, box, m.density_kg_per_m3,
                                       "dem_bench impact scene, " + std::to_string(grains.size()) +
                                           " grains, length " + FormatNumber(opt.length_m) + " m");
      impactfit::data::AtomicTextFile params(opt.write_lammps + ".params");
      auto& out = params.stream();
      auto var = [&](const char* name, double v, const char* what) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "variable %-12s string %s", name, FormatNumber(v).c_str());
        out << buf << "  # " << what << '\n';
      };
      out << "# Written by dem_bench --write-lammps (constant stiffness rule); SI units.\n";
      var("dt", probe.time_step_s(), "engine time step 0.2*sqrt(m_min/k_max) [s]");
      var("kn", kn, "normal stiffness (kn/D)*D_mean [N/m]");
      var("kt", kt, "tangential stiffness (ks/D)*D_mean [N/m]");
      var("mu_grain", m.grain_friction, "grain-grain friction");
      var("mu_base", walls[0].friction, "base z = 0");
      var("mu_side", walls[1].friction, "side walls y = 0 and y = width");
      var("mu_obstacle", walls[3].friction, "obstacle x = 0");
      var("width", width, "channel width [m]");
      var("skin", opt.skin_m, "Verlet skin [m]");
      var("gravity", -cfg.gravity_m_per_s2.z, "gravity along -z [m/s^2]");
      var("d_mean", probe.mean_diameter_m(), "mean grain diameter [m]");
      var("grains", static_cast<double>(grains.size()), "grains");
      params.Commit();
      std::printf("lammps: wrote %s and %s.params (dt = %.17g s, kn = %.17g N/m, kt = %.17g N/m, "
                  "D_mean = %.17g m)\n",
                  opt.write_lammps.c_str(), opt.write_lammps.c_str(), probe.time_step_s(), kn, kt,
                  probe.mean_diameter_m());
      if (!opt.time_too && opt.trace_every == 0) return 0;
    }
    if (opt.trace_every > 0) {
      // Values the engine reports after Advance() belong to the last
      // completed step (engine.step() - 1): forces at x_n, velocities v_n,
      // what LAMMPS's thermo output prints at step n.
      Engine engine(make_config(1, opt.rule), grains, walls);
      std::printf("trace: dt = %.17g s, rule %s\n", engine.time_step_s(),
                  std::string(impactfit::dem::ToString(opt.rule)).c_str());
      std::printf("trace step t_s obstacle_fx_N base_fz_N kinetic_J contacts_per_grain\n");
      for (long s = 0; s <= opt.steps; ++s) {
        const auto status = engine.Advance(1);
        if (!status.ok) throw std::runtime_error(status.message);
        if (s % opt.trace_every != 0) continue;
        std::printf("trace %ld %.9g %.9g %.9g %.9g %.6f\n", s,
                    static_cast<double>(s) * engine.time_step_s(), engine.wall_force_N(3).x,
                    engine.wall_force_N(0).z, engine.energy().kinetic_J,
                    engine.contacts_per_particle());
      }
      return 0;
    }
    double steps_per_contact = 0.0, dt = 0.0;
    std::vector<Vec3> reference;
    bool identical = true;
    std::string phase_lines;
    // Two timed windows per thread count: the first steps of the impact
    // (t = 0: the front hits the obstacle, most grains still in free flight)
    // and a later window once the compaction front has swept the block.
    struct Window {
      std::string name;
      long start;
    };
    std::vector<Window> windows = {{"impact", 0}};
    if (opt.late > opt.steps) windows.push_back({"compacted", opt.late});
    std::vector<double> base_ns(windows.size(), 0.0);
    std::string table;
    for (int threads : opt.threads) {
      Engine engine(make_config(threads, opt.rule), grains, walls);
      if (threads == opt.threads.front())
        std::printf("pair selection: %s\n", engine.vector_pair_selection() ? "AVX-512" : "scalar");
      for (std::size_t w = 0; w < windows.size(); ++w) {
        auto status = engine.Advance(windows[w].start - engine.step());
        if (!status.ok) throw std::runtime_error(status.message);
        const long rebuilds0 = static_cast<long>(engine.neighbour_rebuilds());
        const impactfit::dem::PhaseTimes phases0 = engine.phase_times();
        double contacts = 0.0;
        timespec cpu0{}, cpu1{};
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu0);
        const auto start = std::chrono::steady_clock::now();
        status = engine.Advance(opt.steps, [&] { contacts += engine.contacts_per_particle(); });
        if (!status.ok) throw std::runtime_error(status.message);
        const double wall_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu1);
        const double cpu_s = static_cast<double>(cpu1.tv_sec - cpu0.tv_sec) +
                             1e-9 * static_cast<double>(cpu1.tv_nsec - cpu0.tv_nsec);
        const double n = static_cast<double>(engine.size());
        const double ns = wall_s * 1e9 / (n * static_cast<double>(opt.steps));
        if (base_ns[w] == 0.0) base_ns[w] = ns;
        contacts /= static_cast<double>(opt.steps);
        char line[512];
        std::snprintf(line, sizeof line,
                      "| %s (t = %.3f s) | %d | %ld | %.3f | %.3f | %.1f | %.1f | %.2f | %.2f | %.2f | %.0f | %ld |\n",
                      windows[w].name.c_str(), engine.time_s() - static_cast<double>(opt.steps) * engine.time_step_s(),
                      threads, opt.steps, wall_s, cpu_s, ns,
                      cpu_s * 1e9 / (n * static_cast<double>(opt.steps) * threads), base_ns[w] / ns,
                      contacts, static_cast<double>(engine.neighbour_pairs()) / n,
                      engine.bytes_per_particle(),
                      static_cast<long>(engine.neighbour_rebuilds()) - rebuilds0);
        table += line;
        const impactfit::dem::PhaseTimes& ph = engine.phase_times();
        phase_lines += "| " + windows[w].name + " | " + std::to_string(threads) + " | " +
                       Ns(ph.rebuild_s - phases0.rebuild_s, n, opt.steps) + " | " +
                       Ns(ph.pair_forces_s - phases0.pair_forces_s, n, opt.steps) + " | " +
                       Ns(ph.gather_integrate_s - phases0.gather_integrate_s, n, opt.steps) +
                       " | " + Ns(ph.measure_s - phases0.measure_s, n, opt.steps) + " | " +
                       Counts(engine.pair_block_bounds()) + " / " +
                       Counts(engine.gather_block_bounds()) + " |\n";
      }
      std::vector<Vec3> final_pos(engine.size());
      for (std::size_t i = 0; i < engine.size(); ++i) final_pos[i] = engine.position(i);
      if (reference.empty()) {
        reference = final_pos;
        steps_per_contact = engine.steps_per_contact();
        dt = engine.time_step_s();
      } else {
        for (std::size_t i = 0; i < final_pos.size(); ++i) {
          if (std::memcmp(&final_pos[i], &reference[i], sizeof(Vec3)) != 0) identical = false;
        }
      }
    }
    std::printf("dt = %.4g s, %.1f steps per contact (shortest contact)\n\n", dt, steps_per_contact);
    std::printf("| window | threads | steps | wall s | cpu s | ns/particle-step (wall) | cpu ns/particle-step/thread | speed-up (wall) | contacts/grain | pairs/grain | bytes/grain | rebuilds |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n%s", table.c_str());
    std::printf("\nns per particle-step by phase%s:\n\n| window | threads | rebuild | pair forces | gather+walls+integrate | reductions | blocks per thread at the end (pair / gather pass) |\n|---|---|---|---|---|---|---|\n%s",
                opt.unfused ? "" : " (fused passes: pair forces are timed with the gather; --unfused splits them)",
                phase_lines.c_str());
    std::printf("\nfinal positions bitwise identical across thread counts: %s\n",
                identical ? "yes" : "NO");
    // FNV-1a over the final positions' bytes: compares builds of the engine
    // (an optimisation must not change a bit of the trajectory).
    std::uint64_t hash = 1469598103934665603ull;
    for (const Vec3& x : reference) {
      unsigned char bytes[sizeof(Vec3)];
      std::memcpy(bytes, &x, sizeof bytes);
      for (unsigned char c : bytes) hash = (hash ^ c) * 1099511628211ull;
    }
    std::printf("final positions hash (FNV-1a): %016llx\n", static_cast<unsigned long long>(hash));
    std::printf("(contacts/grain: grain-grain pairs counted once, plus grain-wall contacts, averaged over\n the timed steps; pairs/grain: Verlet-list pairs at the end of the window)\n");
    return identical ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
