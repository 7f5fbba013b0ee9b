// The confined test (paper §3.1.2, docs/model.md §2.5 "Confined variant"): the
// compression-wave velocity u_m of a granular mass, measured two ways.
//
// Set-up. The impact scene with a vertical front (alpha0 = 90°) and a rigid
// smooth lid at z = h0 over the whole mass: a prism of length L, height h0
// and width b = 8 D, contact-free at porosity n0, moving at u0 towards the
// obstacle x = 0 at t = 0, with gravity and the impact's friction (grains
// mu_s, base mu_b, obstacle mu_w; lid and lateral walls smooth). The mass
// cannot rise, so the impact resembles a rod hitting a wall: a compression
// front leaves the obstacle; behind it the grains are (nearly) at rest.
//
// Frame of u_m. Let the front move at u_m RELATIVE TO THE INCOMING GRAINS
// (in the lab it moves upstream at u_m - u0). Per unit time and area it then
// swallows the mass rho·u_m, rho = rho_s·(1 - n0), and stops it from u0, so
// the force per unit width on the obstacle is the linear impulse
//     f = rho·u0·u_m·h0                                   (paper §3.1.2)
// while the front travels. This is the u_m of Eqs. 9-10 and 20.
//
// (a) Impulse measure: u_m = f_plateau / (rho·u0·h0). f(t) = F_x/b is the
// obstacle force averaged over every step of each sample interval. The
// plateau window runs from the front's arrival at the nearest station (so
// the initial transient of the first layers is excluded) to its arrival at
// the farthest one (at 0.7 L by default, so the release wave reflected from
// the free back, which can only start once the front reaches the back at
// t ~ L/u_m, cannot have returned to the obstacle). The station times set
// the window only; the value of u_m comes from the force alone. Its scatter
// is the standard deviation of the samples in the window; its standard
// error comes from block means (8 blocks, so that correlated samples are
// not counted as independent).
//
// (b) Front measure. Stations are MATERIAL slabs: the grains whose initial
// centre lies within slab_half_width of x = X_s (X_s < 0, the whole cross
// section). A slab moves at u0 until the front reaches it; its arrival time
// t_s is when the slab's mean x-velocity first drops below
// arrival_fraction·u0 (default u0/2; linear interpolation between samples
// taken every station_every_steps steps).
// Front and slab meet when X_s + u0·t = -(u_m - u0)·t, i.e. t_s = -X_s/u_m:
// in material coordinates the front moves at exactly the u_m of (a). u_m is
// 1/slope of the least-squares line t_s = t_0 + d_s/u_m through the station
// distances d_s = -X_s (the arrival times carry the measurement error, the
// distances are exact); its standard error is the slope's, propagated:
// se(u_m) = se(slope)/slope².
//
// Plausible range: a 1D chain of touching grains of diameter D and mass
// m = rho_s·pi·D³/6 joined by springs k carries long waves at
//     c_chain = D·sqrt(k/m)
// (k by the stiffness rule for two grains of diameter D: series gives
// (kn/D)·D/2, i.e. c_chain = sqrt(3·(kn/D)/(pi·rho_s)) = 332 m/s for the paper's
// values, independent of D; mean gives (kn/D)·D, 469 m/s). A loose 3D
// packing (n0 = 0.40-0.55, few load-bearing contacts, gaps to close) is
// softer than the straight chain, so u_m < c_chain is expected.
//
// What the measurements show (docs/wave-speed.md). The packing starts
// contact-free, so the front is partly a compaction front: it stops the
// grains to well below u0/2 within a few D, but they keep creeping (a few
// tenths of u0 on average) long after, so the force is not flat (it falls by
// 20-40 % across the window; its trend line is reported) and the impulse
// measure reads below the front measure (by 0-13 % at n0 = 0.45, by 40-50 %
// at n0 >= 0.50, where the packing is so loose that the front is a slow
// compaction wave). u_m grows with u0 (series, paper resolution: 121, 143,
// 165 m/s front at u0 = 2, 4, 8), so the test runs by default at the
// reference impact's u0 = 8 m/s, as the paper's Fig. 5 does.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "impactfit/dem/config.h"
#include "impactfit/impact/impact_setup.h"
#include "impactfit/scene/packing.h"
#include "impactfit/scene/scene_config.h"
#include "impactfit/core/error.h"

namespace impactfit::impact {

struct ConfinedTestConfig {
  // The prism. confined and alpha0 are overridden (true, 90°) by the test.
  scene::SceneConfig scene;
  scene::PackingOptions packing;
  // 8 m/s: the reference impact (T01), which the paper's confined test (Fig. 5) uses.
  double u0_m_per_s = 8.0;
  FrictionConfig friction;
  dem::EngineConfig engine;  // material (stiffness rule), numerics, threads

  int station_count = 6;
  double first_station_distance_m = 2.0;  // -X of the nearest station
  double last_station_fraction = 0.7;     // -X of the farthest station / L
  double slab_half_width_m = 0.2;         // slab: |x_initial - X_s| <= this
  int station_every_steps = 4;            // slab velocities sampled this often
  // A slab has "arrived" when its mean x-velocity drops below this times u0.
  double arrival_fraction = 0.5;
  double force_interval_s = 5e-4;         // f(t) sample interval (average over steps)
  // Time limit: L / min_front_speed (the front is then "not seen": an error).
  double min_front_speed_m_per_s = 20.0;

  // "field = value; must be ..." for each violated rule (scene rules included).
  Violations Validate() const;
};

// Least-squares line t = t0 + d/u_m through (distance, arrival time) pairs.
struct FrontFit {
  double um_m_per_s = 0.0;
  double um_std_error_m_per_s = 0.0;  // 0 with exactly 2 stations
  double t0_s = 0.0;                  // intercept: the front's delay at the obstacle
  double residual_rms_s = 0.0;
  std::size_t stations = 0;
};
// Throws std::invalid_argument for < 2 points, mismatched sizes, equal
// distances or a non-positive slope (no front travelling away from the wall).
FrontFit FitFrontSpeed(const std::vector<double>& distance_m, const std::vector<double>& arrival_s);

// Mean of y over t in [t_begin, t_end], the samples' standard deviation and
// the standard error of the mean from `blocks` contiguous block means.
struct PlateauStats {
  double mean = 0.0;
  double std_dev = 0.0;
  // Least-squares line through the window's samples, evaluated at its ends:
  // how far the "plateau" is from flat.
  double line_begin = 0.0, line_end = 0.0;
  double std_error = 0.0;
  std::size_t samples = 0;
};
// Throws std::invalid_argument if fewer than 2·blocks samples fall in the window.
PlateauStats Plateau(const std::vector<double>& t_s, const std::vector<double>& y, double t_begin_s,
                     double t_end_s, int blocks = 8);

// c_chain = D·sqrt(k/m) (see the essay) for grains of diameter D.
double ChainWaveSpeed_m_per_s(const dem::MaterialConfig& material, double diameter_m);

struct ConfinedTestResult {
  std::size_t particles = 0;
  double porosity = 0.0;              // of the generated packing
  double bulk_density_kg_per_m3 = 0;  // rho = rho_s (1 - porosity)
  double time_step_s = 0.0;
  std::int64_t steps = 0;
  double simulated_s = 0.0;
  double packing_wall_s = 0.0;
  double dem_wall_s = 0.0;
  double chain_speed_m_per_s = 0.0;   // c_chain at the mean diameter D

  // (a) impulse
  double f_plateau_kN_per_m = 0.0;
  double f_scatter_kN_per_m = 0.0;    // std. deviation of the samples in the window
  double f_std_error_kN_per_m = 0.0;
  double f_line_begin_kN_per_m = 0.0, f_line_end_kN_per_m = 0.0;  // trend over the window
  double window_begin_s = 0.0, window_end_s = 0.0;
  double um_impulse_m_per_s = 0.0;
  double um_impulse_std_error_m_per_s = 0.0;

  // (b) front
  std::vector<double> station_x_m;     // initial (material) x of each station
  std::vector<double> station_grains;  // grains per slab
  std::vector<double> arrival_s;
  FrontFit front;

  // um_impulse / um_front - 1, and the difference in combined standard errors.
  double relative_difference = 0.0;
  double difference_sigmas = 0.0;

  std::vector<double> force_time_s, force_kN_per_m;  // the f(t) record (interval ends)
};

// Called every few hundred steps: simulated time, time limit, stations reached.
using ConfinedProgress =
    std::function<void(double t_s, double limit_s, std::size_t arrived, std::size_t stations,
                       std::size_t particles)>;

// Builds the scene, runs the DEM until the front has passed the farthest
// station, measures. Throws InputError for a bad config, std::runtime_error
// if the engine blows up or the front does not reach every station in time.
ConfinedTestResult RunConfinedTest(const ConfinedTestConfig& config,
                                   const ConfinedProgress& progress = {});

}  // namespace impactfit::impact
