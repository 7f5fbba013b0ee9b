// paper_scene_bench: speed of the DEM engine on the paper's own scene, the
// workload of `impactfit simulate` and of the campaigns.
//
// The scene is Test 1 of the paper (T01 = campaign row C23: h0 3 m, alpha0
// 60°, L 60 m, n0 0.45, u0 8 m/s) at a preset (default paper: D = 0.2 m,
// about 31,900 grains in a channel 8D = 1.6 m wide), built exactly as
// `impactfit simulate --case T01 --preset paper` builds it: the same scene
// (pipeline::PlanSimulation, then scene::BuildScene, seed 1), the same impact
// settings (impact::MakeImpactSetup: frictions, probes, time step, skin,
// overlap guard from the preset); only the stepping differs (Advance, no
// sampling to a file).
// For each u0 and thread count it steps from t = 0 to the start of the dense
// window (after the impact: the compacted pile against the obstacle) and
// times `--steps` steps there, printing ns per particle-step (wall, and CPU
// per thread), contacts per grain (grain-grain pairs counted once, plus
// grain-wall contacts, averaged over the window: the density of the
// workload), listed pairs per grain and rebuilds, and an FNV-1a hash of the
// final positions, which must be the same for every thread count.
//
// Usage: paper_scene_bench [--u0 8,12] [--threads 1,2] [--dense-from T_s]
//                          [--steps S] [--impact] [--preset paper|quick]
//                          [--h0 M --alpha0 DEG --L M --n0 X] [--seed N]
//                          [--trace DT_s --until T_s]
// --impact: also times the first S steps (t = 0: the front meets the wall,
//   most grains still in free flight).
// --trace DT: instead of timing, steps on the first thread count to --until
//   and prints every DT of simulated time the contacts per grain, the
//   kinetic energy and the obstacle force (to see where the dense phase
//   begins).
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "impactfit/dem/engine.h"
#include "impactfit/impact/impact_setup.h"
#include "impactfit/pipeline/simulation.h"
#include "impactfit/scene/packing.h"
#include "impactfit/scene/scene.h"

namespace {

using impactfit::dem::Engine;

struct Options {
  std::vector<double> u0{8.0, 12.0};
  std::vector<int> threads{1, 2};
  double dense_from_s = 1.0;
  long steps = 2000;
  bool impact = false;
  std::string preset = "paper";
  double h0 = 3.0, alpha0 = 60.0, L = 60.0, n0 = 0.45;
  std::uint64_t seed = 1;
  double trace_dt = 0.0, until_s = 3.0;
};

constexpr const char* kUsage =
    "usage: paper_scene_bench [--u0 8,12] [--threads 1,2] [--dense-from T_s] [--steps S] [--impact] "
    "[--preset paper|quick] [--h0 M --alpha0 DEG --L M --n0 X] [--seed N] [--trace DT_s --until T_s]";

template <class T>
std::vector<T> ParseList(const std::string& list) {
  std::vector<T> out;
  std::size_t pos = 0;
  while (pos < list.size()) {
    const std::size_t comma = list.find(',', pos);
    out.push_back(static_cast<T>(std::atof(list.substr(pos, comma - pos).c_str())));
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return out;
}

Options Parse(int argc, char** argv) {
  Options o;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto next = [&]() -> const char* {
      if (k + 1 >= argc) throw std::runtime_error("missing value after " + a);
      return argv[++k];
    };
    if (a == "--u0") {
      o.u0 = ParseList<double>(next());
    } else if (a == "--threads") {
      o.threads = ParseList<int>(next());
    } else if (a == "--dense-from") {
      o.dense_from_s = std::atof(next());
    } else if (a == "--steps") {
      o.steps = std::atol(next());
    } else if (a == "--impact") {
      o.impact = true;
    } else if (a == "--preset") {
      o.preset = next();
    } else if (a == "--h0") {
      o.h0 = std::atof(next());
    } else if (a == "--alpha0") {
      o.alpha0 = std::atof(next());
    } else if (a == "--L") {
      o.L = std::atof(next());
    } else if (a == "--n0") {
      o.n0 = std::atof(next());
    } else if (a == "--seed") {
      o.seed = std::strtoull(next(), nullptr, 10);
    } else if (a == "--trace") {
      o.trace_dt = std::atof(next());
    } else if (a == "--until") {
      o.until_s = std::atof(next());
    } else {
      throw std::runtime_error("unknown option " + a + " (" + kUsage + ")");
    }
  }
  if (o.steps < 1 || o.u0.empty() || o.threads.empty() || !(o.dense_from_s >= 0.0)) {
    throw std::runtime_error("--steps must be >= 1, --dense-from >= 0, --u0 and --threads non-empty");
  }
  return o;
}

// The scene and settings of `impactfit simulate` for these inputs at the
// preset: the pipeline's own plan (pipeline::PlanSimulation: D from the
// preset, skin = skin_over_D x D, the preset's time-step safety, output
// interval and overlap guard, the default frictions and material).
impactfit::impact::ImpactSetup MakeSetup(const Options& o, double u0, int threads,
                                         impactfit::scene::Scene* scene_out) {
  impactfit::pipeline::SimulationRequest q;
  q.h0_m = o.h0;
  q.alpha0_deg = o.alpha0;
  q.L_m = o.L;
  q.n0 = o.n0;
  q.u0_m_per_s = u0;
  q.preset = o.preset;
  q.seed = o.seed;
  q.threads = threads;
  const impactfit::pipeline::SimulationPlan plan = impactfit::pipeline::PlanSimulation(q);
  if (scene_out->packing.radius_m.empty()) *scene_out = impactfit::scene::BuildScene(plan.scene, {});
  return impactfit::impact::MakeImpactSetup(*scene_out, plan.settings);
}

double CpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::uint64_t PositionHash(const Engine& e) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < e.size(); ++i) {
    const impactfit::dem::Vec3 x = e.position(i);
    unsigned char bytes[sizeof x];
    std::memcpy(bytes, &x, sizeof bytes);
    for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  }
  return h;
}

// The obstacle wall's index among the setup's walls.
std::size_t ObstacleIndex(const impactfit::impact::ImpactSetup& s) {
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    if (s.walls[w].name == impactfit::impact::kObstacleWall) return w;
  }
  throw std::runtime_error("no obstacle wall in the setup");
}

struct Window {
  double start_s = 0, wall_s = 0, cpu_s = 0, contacts = 0, pairs = 0;
  long rebuilds = 0;
};

// Times `steps` steps from the engine's current state.
Window TimeWindow(Engine& engine, long steps) {
  Window w;
  w.start_s = engine.time_s();
  const long rebuilds0 = static_cast<long>(engine.neighbour_rebuilds());
  const double cpu0 = CpuSeconds();
  const auto start = std::chrono::steady_clock::now();
  const auto status = engine.Advance(steps, [&] { w.contacts += engine.contacts_per_particle(); });
  if (!status.ok) throw std::runtime_error(status.message);
  w.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  w.cpu_s = CpuSeconds() - cpu0;
  w.contacts /= static_cast<double>(steps);
  w.pairs = static_cast<double>(engine.neighbour_pairs()) / static_cast<double>(engine.size());
  w.rebuilds = static_cast<long>(engine.neighbour_rebuilds()) - rebuilds0;
  return w;
}

void Trace(const Options& o, double u0, impactfit::scene::Scene* scene) {
  const impactfit::impact::ImpactSetup setup = MakeSetup(o, u0, o.threads.front(), scene);
  Engine engine(setup.config, setup.particles, setup.walls);
  const std::size_t obstacle = ObstacleIndex(setup);
  std::printf("trace u0 %g: %zu grains, dt %.4g s\n", u0, engine.size(), engine.time_step_s());
  std::printf("trace t_s contacts_per_grain kinetic_J obstacle_kN_per_m\n");
  double next = 0.0;
  while (engine.time_s() < o.until_s) {
    const auto status = engine.Advance(1);
    if (!status.ok) throw std::runtime_error(status.message);
    if (engine.time_s() + 1e-12 < next) continue;
    std::printf("trace %.3f %.3f %.6g %.6g\n", engine.time_s(), engine.contacts_per_particle(),
                engine.energy().kinetic_J,
                engine.wall_force_N(obstacle).x / setup.channel_width_m / 1e3);
    std::fflush(stdout);
    next += o.trace_dt;
  }
}

}  // namespace

int main(int argc, char** argv) noexcept {
  try {
    const Options o = Parse(argc, argv);
    impactfit::scene::Scene scene;
    const auto pack_start = std::chrono::steady_clock::now();
    // The scene is the same for every u0 (the packing does not depend on it).
    (void)MakeSetup(o, o.u0.front(), o.threads.front(), &scene);
    const double pack_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - pack_start).count();
    std::printf("scene: h0 %g m, alpha0 %g, L %g m, n0 %g, preset %s (D = %g m), seed %llu: %zu grains, "
                "porosity %.4f, packed in %.2f s\n",
                o.h0, o.alpha0, o.L, o.n0, o.preset.c_str(), scene.config.D_m,
                static_cast<unsigned long long>(o.seed), scene.packing.radius_m.size(),
                scene.packing.porosity, pack_s);
    if (o.trace_dt > 0.0) {
      for (double u0 : o.u0) Trace(o, u0, &scene);
      return 0;
    }
    std::string table;
    bool identical = true;
    for (double u0 : o.u0) {
      double base_dense = 0.0, base_impact = 0.0;
      std::uint64_t reference = 0;
      for (int threads : o.threads) {
        const impactfit::impact::ImpactSetup setup = MakeSetup(o, u0, threads, &scene);
        Engine engine(setup.config, setup.particles, setup.walls);
        const double n = static_cast<double>(engine.size());
        auto row = [&](const char* name, const Window& w, double& base) {
          const double ns = w.wall_s * 1e9 / (n * static_cast<double>(o.steps));
          if (base == 0.0) base = ns;
          char line[400];
          std::snprintf(line, sizeof line,
                        "| %g | %s (t = %.3f s) | %d | %ld | %.2f | %.1f | %.1f | %.2f | %.2f | %.2f | %ld |\n",
                        u0, name, w.start_s, threads, o.steps, w.wall_s, ns,
                        w.cpu_s * 1e9 / (n * static_cast<double>(o.steps) * threads), base / ns,
                        w.contacts, w.pairs, w.rebuilds);
          table += line;
        };
        if (o.impact) row("impact", TimeWindow(engine, o.steps), base_impact);
        const auto to_dense = static_cast<std::int64_t>(std::ceil(o.dense_from_s / engine.time_step_s())) -
                              engine.step();
        if (to_dense > 0) {
          const auto status = engine.Advance(to_dense);
          if (!status.ok) throw std::runtime_error(status.message);
        }
        row("dense", TimeWindow(engine, o.steps), base_dense);
        const std::uint64_t h = PositionHash(engine);
        if (threads == o.threads.front()) {
          reference = h;
          std::printf("u0 %g: dt = %.4g s, %.1f steps per contact; final positions hash %016llx\n", u0,
                      engine.time_step_s(), engine.steps_per_contact(),
                      static_cast<unsigned long long>(h));
        } else if (h != reference) {
          identical = false;
        }
      }
    }
    std::printf("\n| u0 m/s | window | threads | steps | wall s | ns/particle-step (wall) | cpu ns/particle-step/thread | speed-up (wall) | contacts/grain | pairs/grain | rebuilds |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n%s", table.c_str());
    std::printf("\nfinal positions bitwise identical across thread counts: %s\n", identical ? "yes" : "NO");
    std::printf("(contacts/grain: grain-grain pairs counted once plus grain-wall contacts, averaged over\n"
                " the window; pairs/grain: Verlet-list pairs at the end of the window)\n");
    return identical ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
