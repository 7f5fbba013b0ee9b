// Packing generator speed and quality: particles, porosity reached, largest
// overlap (the exact check's smallest gap, as overlap = max(0, -gap)),
// FIRE iterations, wall seconds and CPU seconds (the machine may be shared),
// and an FNV-1a hash of the final positions and radii (so a change meant to
// keep the packings bit for bit can be checked), one line per case, on one
// thread.
//
// Usage: packing_bench                      (the standard table)
//        packing_bench h0 alpha0 L n0 D [seed] [confined 0|1] [Dmax/Dmin] [b/D]
#include <chrono>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "impactfit/scene/packing.h"

namespace {

using impactfit::scene::SceneConfig;

std::uint64_t Hash(const impactfit::scene::Packing& p) {
  std::uint64_t h = 1469598103934665603ull;
  for (const auto* v : {&p.x_m, &p.y_m, &p.z_m, &p.radius_m})
    for (const double d : *v) {
      unsigned char bytes[sizeof d];
      std::memcpy(bytes, &d, sizeof d);
      for (const unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
    }
  return h;
}

void Run(const std::string& label, const SceneConfig& cfg) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  const impactfit::scene::Packing p = impactfit::scene::GeneratePacking(cfg);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const auto check = impactfit::scene::CheckGaps(p, cfg.Geometry().BoundaryPlanes());
  const double min_gap = std::min(check.min_pair_gap_m, check.min_plane_gap_m);
  std::printf("%-28s %9zu %8.4f %8.4f %12.3e %12.3e %9lld %8lld %8.2f %8.2f  %016llx\n", label.c_str(),
              p.size(), cfg.n0, p.porosity, min_gap < 0 ? -min_gap : 0.0, min_gap,
              static_cast<long long>(p.iterations), static_cast<long long>(p.neighbour_rebuilds), s, cpu_s,
              static_cast<unsigned long long>(Hash(p)));
  std::fflush(stdout);
}

SceneConfig Make(double h0, double alpha0, double L, double n0, double D) {
  SceneConfig c;
  c.h0_m = h0;
  c.alpha0_deg = alpha0;
  c.L_m = L;
  c.n0 = n0;
  c.D_m = D;
  return c;
}

}  // namespace

int main(int argc, char** argv) noexcept {
  try {
    std::printf("%-28s %9s %8s %8s %12s %12s %9s %8s %8s %8s  %s\n", "case", "particles", "n0", "reached",
                "max_overlap", "min_gap_m", "iters", "rebuilds", "seconds", "cpu_s", "positions_hash");
    if (argc >= 6) {
      SceneConfig c = Make(std::atof(argv[1]), std::atof(argv[2]), std::atof(argv[3]),
                           std::atof(argv[4]), std::atof(argv[5]));
      if (argc >= 7) c.seed = std::strtoull(argv[6], nullptr, 10);
      if (argc >= 8) c.confined = std::atoi(argv[7]) != 0;
      if (argc >= 9) c.diameter_ratio = std::atof(argv[8]);
      if (argc >= 10) c.width_factor = std::atof(argv[9]);
      Run("custom", c);
      return 0;
    }
    // ~50,000 grains: h0 3, D 0.2 (b = 1.6 m), L = 95 m.
    Run("50k alpha60 n0=0.45", Make(3, 60, 95, 0.45, 0.2));
    Run("50k alpha60 n0=0.40", Make(3, 60, 86, 0.40, 0.2));
    // T01 (h0 3, alpha0 60, L 60) at the paper's resolution D/h0 = 1/15.
    Run("T01 D0.2 n0=0.45", Make(3, 60, 60, 0.45, 0.2));
    Run("T01 D0.2 n0=0.40", Make(3, 60, 60, 0.40, 0.2));
    Run("T01 D0.2 n0=0.55", Make(3, 60, 60, 0.55, 0.2));
    // The lowest porosity allowed for T01 (SceneConfig::MinReachablePorosity).
    Run("T01 D0.2 n0=0.392", Make(3, 60, 60, 0.392, 0.2));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
