// Contact-free polydisperse packing of the prism (docs/model.md §2.4, paper §2 (i)).
//
// Goal: N grains with diameters uniform by number on [Dmin, Dmax], centres
// inside the prism P (geometry.h), no two grains overlapping and no grain
// crossing any of P's six boundary planes (every gap >= 0), at the target
// porosity n0 = 1 - (solid volume)/V(P) exactly, reproducibly for a seed.
//
// Why not random sequential addition: RSA never moves a placed grain, so it
// jams at solid fractions 0.38-0.42 (n0 ~ 0.6), far from the paper's
// n0 = 0.40-0.55. We instead place all grains at once, overlapping, and move
// them apart:
//
// 1. Sizes. N = round((1 - n0) V / E[pi d^3 / 6]) for d uniform on
//    [Dmin, Dmax]. Diameters are drawn stratified (one uniform draw in each of
//    N equal sub-intervals, then shuffled), which keeps the sample moments at
//    the distribution's to O(N^-3/2), on the range shrunk by 1/N; all are then
//    scaled by s = cbrt(target / sum) so the solid volume is exactly
//    (1 - n0) V. |s - 1| <= ~1/(6N) stays inside the 1/N margin, so every
//    diameter lies in [Dmin, Dmax] (checked; a violation is a logic error).
// 2. Insertion. Each centre is drawn uniformly in the part of P at distance
//    >= insertion_margin * r from every boundary plane (rejection sampling);
//    grains overlap each other and, with the default margin 0, the planes.
//    Margin 0 lets the plane penalty press grains against the planes, which
//    fills the loose layers along them better: in T01 (n0 = 0.45) the core
//    (x in [-40, -20] m, > 2 D from the y and z planes) has porosity 0.421
//    with margin 0 and 0.396 with margin 1. Flat walls always leave a loose
//    layer (porosity ~0.6 within D/2 of a wall), so the core of a narrow
//    channel (b = 8 D) is denser than the prism average n0.
// 3. Overlap removal. With radii inflated by the factor (1 + inflation), we
//    minimise the soft energy
//        E = sum_pairs 1/2 (a_i + a_j - |x_i - x_j|)_+^2
//          + sum_grains sum_planes 1/2 (a_i - dist_plane(x_i))_+^2
//    with FIRE (Bitzek et al. 2006, PRL 97 170201; the semi-implicit Euler
//    variant of Guenole et al. 2020, Comp. Mat. Sci. 175 109584), unit masses
//    and unit stiffness, a Verlet neighbour list (skin 0.1 D, rebuilt from a
//    cell list whenever a grain has moved more than half the skin). Below the
//    jamming density the minimum is E = 0 on a set with non-empty interior,
//    so the iteration stops at the first state where no inflated pair or
//    plane overlaps at all: there, every true gap is >= inflation * r > 0.
//    The boundary planes are part of E (a penalty), not a projection, so the
//    walls and grains are treated alike.
// 4. Exact check. CheckGaps() recomputes, with the true radii and an
//    independent cell list, the smallest grain-grain and grain-plane gap; the
//    generator throws std::logic_error if either is negative.
//
// Reachable density. Energy minimisation from a random start jams near the
// random-close-packing fraction of the polydisperse mixture (solid fraction
// ~0.65), reduced by the loose layers along the six planes (b = 8 D is
// narrow). Near that point the FIRE iteration count grows without bound, so
// SceneConfig::MinReachablePorosity() (scene_config.h, with the measured
// jamming points) refuses requests within ~0.01 of it. Staged growth (first
// minimising at radii scaled by 0.8-0.95) was tried and jammed no later.
//
// Speed (packing_bench, one thread, CPU seconds; GCC 12, Release -O3):
// 50,727 grains at n0 = 0.45 in 1.4 s (438 iterations); 50,048 at n0 = 0.40
// in 9.7 s (4,406 iterations); T01 (h0 3, alpha0 60, L 60, D 0.2, D/h0 =
// 0.067): 31,866 grains at 0.45 in 0.8 s, 34,763 at 0.40 in 8.4 s, 35,227 at
// 0.392 (just above its bound) in 12 s. Peak memory ~300 bytes per grain.
// FIRE settings: dt 0.05 -> at most 0.5 (1.0 diverges), alpha 0.1, f_alpha
// 0.99, f_inc 1.1, f_dec 0.5, N_delay 5.
//
// Determinism: one thread, std::mt19937_64 (its output sequence is fixed by
// the C++ standard) turned into doubles by our own code, a fixed operation
// order: the same seed gives bitwise the same packing on the same build.
// The grains are returned sorted by a cell index (x-major), which keeps
// neighbours close in memory for the DEM engine.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "impactfit/scene/geometry.h"
#include "impactfit/scene/scene_config.h"
#include "impactfit/core/error.h"

namespace impactfit::scene {

struct PackingOptions {
  // Relative radius inflation during overlap removal; the final gaps are
  // >= inflation * r (so the engine starts with no contact at all).
  double inflation = 1e-4;
  // Inserted centres keep at least insertion_margin * r from every plane.
  double insertion_margin = 0.0;
  // FIRE iterations before giving up (std::runtime_error).
  std::int64_t max_iterations = 400'000;
  Violations Validate() const;
};

// Grains as structure of arrays; index i is one grain.
struct Packing {
  std::vector<double> x_m, y_m, z_m, radius_m;
  double prism_volume_m3 = 0;
  double solid_volume_m3 = 0;
  double porosity = 0;        // 1 - solid/prism volume
  double min_gap_m = 0;       // smallest true gap, grain-grain or grain-plane (>= 0)
  std::int64_t iterations = 0;          // FIRE iterations used
  std::int64_t neighbour_rebuilds = 0;  // Verlet-list rebuilds
  std::size_t size() const { return radius_m.size(); }
};

// Result of the exact gap check.
struct GapReport {
  double min_pair_gap_m = 0;   // min over pairs of |xi - xj| - ri - rj (+inf if < 2 grains)
  double min_plane_gap_m = 0;  // min over grains and planes of dist - r
  std::int64_t overlapping_pairs = 0;   // pairs with a negative gap
  std::int64_t plane_violations = 0;    // (grain, plane) with a negative gap
  std::int64_t close_pairs = 0;         // pairs examined by the cell list within one cell
};

// Exact check with a cell list (cell size >= the largest diameter, so every
// pair that could overlap is examined). Independent of the generator's lists.
GapReport CheckGaps(const Packing& packing, const std::vector<Plane>& planes);

// Generates the packing for a feasible config; throws InputError naming
// every violated rule of config and options.
Packing GeneratePacking(const SceneConfig& config, const PackingOptions& options = {});

}  // namespace impactfit::scene
