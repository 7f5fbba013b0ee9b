#include "impactfit/impact/confined_test.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/dem/engine.h"
#include "impactfit/scene/scene.h"

namespace impactfit::impact {
namespace {


double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

scene::SceneConfig ConfinedScene(const scene::SceneConfig& s) {
  scene::SceneConfig c = s;
  c.confined = true;
  c.alpha0_deg = 90.0;
  return c;
}

}  // namespace

Violations ConfinedTestConfig::Validate() const {
  Violations v = ConfinedScene(scene).Validate();
  v.Append(packing.Validate());
  ImpactSettings settings;
  settings.u0_m_per_s = u0_m_per_s;
  settings.friction = friction;
  v.Append(settings.Validate());
  v.Append(engine.Validate());
  if (station_count < 2 || station_count > 100)
    v.Add("station_count = " + std::to_string(station_count) + "; must be in [2, 100]");
  if (!(last_station_fraction > 0.0 && last_station_fraction < 1.0))
    v.Add("last_station_fraction = " + FormatNumber(last_station_fraction) +
                "; must be in (0, 1)");
  if (!(slab_half_width_m > 0.0) || !std::isfinite(slab_half_width_m))
    v.Add("slab_half_width = " + FormatNumber(slab_half_width_m) + "; must be > 0 (m)");
  const double last_m = last_station_fraction * scene.L_m;
  if (!(first_station_distance_m > slab_half_width_m) ||
      !(first_station_distance_m < last_m - 2.0 * slab_half_width_m))
    v.Add("first_station_distance = " + FormatNumber(first_station_distance_m) +
                "; must be > slab_half_width (" + FormatNumber(slab_half_width_m) +
                " m) and < last_station_fraction * L - 2 * slab_half_width (" +
                FormatNumber(last_m - 2.0 * slab_half_width_m) + " m)");
  if (!(arrival_fraction > 0.0 && arrival_fraction < 1.0))
    v.Add("arrival_fraction = " + FormatNumber(arrival_fraction) + "; must be in (0, 1)");
  if (station_every_steps < 1 || station_every_steps > 1000)
    v.Add("station_every_steps = " + std::to_string(station_every_steps) +
                "; must be in [1, 1000]");
  if (!(force_interval_s > 0.0) || !std::isfinite(force_interval_s))
    v.Add("force_interval = " + FormatNumber(force_interval_s) + "; must be > 0 (s)");
  if (!(min_front_speed_m_per_s > 0.0) || !std::isfinite(min_front_speed_m_per_s))
    v.Add("min_front_speed = " + FormatNumber(min_front_speed_m_per_s) +
                "; must be > 0 (m/s)");
  return v;
}

FrontFit FitFrontSpeed(const std::vector<double>& distance_m, const std::vector<double>& arrival_s) {
  if (distance_m.size() != arrival_s.size())
    throw std::invalid_argument("FitFrontSpeed: distances and arrival times differ in number");
  const std::size_t n = distance_m.size();
  if (n < 2) throw std::invalid_argument("FitFrontSpeed: need at least 2 stations");
  double md = 0, mt = 0;
  for (std::size_t i = 0; i < n; ++i) {
    md += distance_m[i];
    mt += arrival_s[i];
  }
  md /= static_cast<double>(n);
  mt /= static_cast<double>(n);
  double sdd = 0, sdt = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sdd += (distance_m[i] - md) * (distance_m[i] - md);
    sdt += (distance_m[i] - md) * (arrival_s[i] - mt);
  }
  if (!(sdd > 0)) throw std::invalid_argument("FitFrontSpeed: all stations at the same distance");
  const double slope = sdt / sdd;  // s/m
  if (!(slope > 0))
    throw std::invalid_argument("FitFrontSpeed: arrival times do not grow with distance");
  FrontFit f;
  f.stations = n;
  f.um_m_per_s = 1.0 / slope;
  f.t0_s = mt - slope * md;
  double ssr = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = arrival_s[i] - (f.t0_s + slope * distance_m[i]);
    ssr += r * r;
  }
  f.residual_rms_s = std::sqrt(ssr / static_cast<double>(n));
  if (n > 2) {
    const double se_slope = std::sqrt(ssr / static_cast<double>(n - 2) / sdd);
    f.um_std_error_m_per_s = se_slope / (slope * slope);
  }
  return f;
}

PlateauStats Plateau(const std::vector<double>& t_s, const std::vector<double>& y, double t_begin_s,
                     double t_end_s, int blocks) {
  if (t_s.size() != y.size()) throw std::invalid_argument("Plateau: t and y differ in size");
  if (blocks < 2) throw std::invalid_argument("Plateau: need at least 2 blocks");
  std::vector<double> w, tw;
  for (std::size_t i = 0; i < t_s.size(); ++i)
    if (t_s[i] >= t_begin_s && t_s[i] <= t_end_s) {
      w.push_back(y[i]);
      tw.push_back(t_s[i]);
    }
  const auto nb = static_cast<std::size_t>(blocks);
  if (w.size() < 2 * nb)
    throw std::invalid_argument("Plateau: " + std::to_string(w.size()) +
                                " samples in the window, need at least " + std::to_string(2 * nb));
  PlateauStats p;
  p.samples = w.size();
  double sum = 0;
  for (double x : w) sum += x;
  p.mean = sum / static_cast<double>(w.size());
  double ss = 0;
  for (double x : w) ss += (x - p.mean) * (x - p.mean);
  p.std_dev = std::sqrt(ss / static_cast<double>(w.size() - 1));
  double mt = 0;
  for (double t : tw) mt += t;
  mt /= static_cast<double>(tw.size());
  double stt = 0, sty = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    stt += (tw[i] - mt) * (tw[i] - mt);
    sty += (tw[i] - mt) * (w[i] - p.mean);
  }
  const double slope = stt > 0 ? sty / stt : 0.0;
  p.line_begin = p.mean + slope * (tw.front() - mt);
  p.line_end = p.mean + slope * (tw.back() - mt);
  // Block means over equal contiguous blocks (the remainder goes to the last).
  const std::size_t per = w.size() / nb;
  std::vector<double> means(nb, 0.0);
  for (std::size_t b = 0; b < nb; ++b) {
    const std::size_t lo = b * per, hi = b + 1 == nb ? w.size() : lo + per;
    for (std::size_t i = lo; i < hi; ++i) means[b] += w[i];
    means[b] /= static_cast<double>(hi - lo);
  }
  double mb = 0;
  for (double m : means) mb += m;
  mb /= static_cast<double>(nb);
  double sb = 0;
  for (double m : means) sb += (m - mb) * (m - mb);
  p.std_error = std::sqrt(sb / static_cast<double>(nb - 1) / static_cast<double>(nb));
  return p;
}

double ChainWaveSpeed_m_per_s(const dem::MaterialConfig& material, double diameter_m) {
  const dem::StiffnessCoefficients k = dem::MakeStiffness(
      material.stiffness_rule, material.normal_stiffness_per_diameter_Pa, diameter_m);
  const double r = 0.5 * diameter_m;
  const double k_N_per_m = k.Evaluate(r, r);
  const double m_kg = material.density_kg_per_m3 * std::numbers::pi * diameter_m * diameter_m *
                      diameter_m / 6.0;
  return diameter_m * std::sqrt(k_N_per_m / m_kg);
}

ConfinedTestResult RunConfinedTest(const ConfinedTestConfig& config,
                                   const ConfinedProgress& progress) {
  Violations violations;
  violations.Append(config.Validate());
  violations.ThrowIfAny();

  ConfinedTestResult r;
  const auto t_pack = std::chrono::steady_clock::now();
  const scene::Scene sc = scene::BuildScene(ConfinedScene(config.scene), config.packing);
  r.packing_wall_s = SecondsSince(t_pack);

  ImpactSettings settings;
  settings.u0_m_per_s = config.u0_m_per_s;
  settings.friction = config.friction;
  settings.engine = config.engine;
  const ImpactSetup setup = MakeImpactSetup(sc, settings);

  const double u0 = config.u0_m_per_s, h0 = sc.config.h0_m, L = sc.config.L_m;
  r.particles = setup.particles.size();
  r.porosity = sc.packing.porosity;
  r.bulk_density_kg_per_m3 = sc.config.rho_s_kg_per_m3 * (1.0 - r.porosity);
  r.chain_speed_m_per_s = ChainWaveSpeed_m_per_s(setup.config.material, sc.config.D_m);

  // Stations (material slabs), equally spaced in distance from the obstacle.
  const auto ns = static_cast<std::size_t>(config.station_count);
  const double d_first = config.first_station_distance_m;
  const double d_last = config.last_station_fraction * L;
  std::vector<std::vector<std::size_t>> slab(ns);
  for (std::size_t s = 0; s < ns; ++s) {
    const double d = d_first + (d_last - d_first) * static_cast<double>(s) /
                                   static_cast<double>(ns - 1);
    r.station_x_m.push_back(-d);
  }
  for (std::size_t i = 0; i < setup.particles.size(); ++i) {
    const double x = setup.particles[i].position_m.x;
    for (std::size_t s = 0; s < ns; ++s)
      if (std::abs(x - r.station_x_m[s]) <= config.slab_half_width_m) slab[s].push_back(i);
  }
  for (std::size_t s = 0; s < ns; ++s) {
    if (slab[s].empty())
      throw InputError("station at x = " + FormatNumber(r.station_x_m[s]) +
                       " m holds no grain; must widen slab_half_width (" +
                       FormatNumber(config.slab_half_width_m) + " m)");
    r.station_grains.push_back(static_cast<double>(slab[s].size()));
  }

  dem::Engine engine(setup.config, setup.particles, setup.walls);
  r.time_step_s = engine.time_step_s();
  std::size_t obstacle = setup.walls.size();
  for (std::size_t w = 0; w < setup.walls.size(); ++w)
    if (setup.walls[w].name == kObstacleWall) obstacle = w;
  if (obstacle == setup.walls.size()) throw std::logic_error("confined test: no obstacle wall");

  const double limit_s = L / config.min_front_speed_m_per_s;
  const double threshold = config.arrival_fraction * u0;
  const double dt = engine.time_step_s();
  const double b = setup.channel_width_m;
  r.arrival_s.assign(ns, -1.0);
  std::vector<double> prev_v(ns, u0);
  double prev_t = 0.0;
  std::size_t arrived = 0;
  double f_sum = 0.0;
  std::int64_t f_steps = 0;
  double next_sample_end = config.force_interval_s;
  const auto t_dem = std::chrono::steady_clock::now();

  while (arrived < ns) {
    if (engine.time_s() > limit_s) {
      std::string missing;
      for (std::size_t s = 0; s < ns; ++s)
        if (r.arrival_s[s] < 0) missing += (missing.empty() ? "" : ", ") + FormatNumber(r.station_x_m[s]);
      throw std::runtime_error("confined test: the compression front did not reach the stations at x = " +
                               missing + " m within " + FormatNumber(limit_s) + " s (L / " +
                               FormatNumber(config.min_front_speed_m_per_s) + " m/s)");
    }
    for (int k = 0; k < config.station_every_steps; ++k) {
      const dem::StepStatus st = engine.Advance(1);
      if (!st.ok) throw std::runtime_error("confined test: " + st.message);
      // Advance computed the forces at t_n = time_s() - dt.
      const double t_n = engine.time_s() - dt;
      if (t_n + 0.5 * dt > next_sample_end && f_steps > 0) {
        r.force_time_s.push_back(next_sample_end);
        r.force_kN_per_m.push_back(f_sum / static_cast<double>(f_steps) / b * 1e-3);
        f_sum = 0.0;
        f_steps = 0;
        next_sample_end += config.force_interval_s;
      }
      f_sum += engine.wall_force_N(obstacle).x;
      ++f_steps;
    }
    // The velocity accessor is the half-step velocity, at time_s() - dt/2.
    const double t_v = engine.time_s() - 0.5 * dt;
    for (std::size_t s = 0; s < ns; ++s) {
      if (r.arrival_s[s] >= 0) continue;
      double v = 0.0;
      for (std::size_t id : slab[s]) v += engine.velocity(id).x;
      v /= static_cast<double>(slab[s].size());
      if (v < threshold) {
        // Linear interpolation of the crossing of u0/2 between the samples.
        const double w = (prev_v[s] - threshold) / (prev_v[s] - v);
        r.arrival_s[s] = prev_t + w * (t_v - prev_t);
        ++arrived;
      }
      prev_v[s] = v;
    }
    prev_t = t_v;
    if (progress && engine.step() % 400 < config.station_every_steps)
      progress(engine.time_s(), limit_s, arrived, ns, r.particles);
  }
  r.dem_wall_s = SecondsSince(t_dem);
  r.steps = engine.step();
  r.simulated_s = engine.time_s();

  // (b) the front.
  std::vector<double> distance_m;
  for (double x : r.station_x_m) distance_m.push_back(-x);
  try {
    r.front = FitFrontSpeed(distance_m, r.arrival_s);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("confined test: front fit failed: ") + e.what());
  }

  // (a) the impulse, over [first station's arrival, last station's arrival].
  r.window_begin_s = *std::min_element(r.arrival_s.begin(), r.arrival_s.end());
  r.window_end_s = *std::max_element(r.arrival_s.begin(), r.arrival_s.end());
  PlateauStats p;
  try {
    p = Plateau(r.force_time_s, r.force_kN_per_m, r.window_begin_s, r.window_end_s);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("confined test: plateau too short (force_interval ") +
                             FormatNumber(config.force_interval_s) + " s): " + e.what());
  }
  r.f_plateau_kN_per_m = p.mean;
  r.f_scatter_kN_per_m = p.std_dev;
  r.f_std_error_kN_per_m = p.std_error;
  r.f_line_begin_kN_per_m = p.line_begin;
  r.f_line_end_kN_per_m = p.line_end;
  const double scale = 1e3 / (r.bulk_density_kg_per_m3 * u0 * h0);  // kN/m -> m/s
  r.um_impulse_m_per_s = p.mean * scale;
  r.um_impulse_std_error_m_per_s = p.std_error * scale;

  r.relative_difference = r.um_impulse_m_per_s / r.front.um_m_per_s - 1.0;
  const double se = std::hypot(r.um_impulse_std_error_m_per_s, r.front.um_std_error_m_per_s);
  r.difference_sigmas = se > 0 ? (r.um_impulse_m_per_s - r.front.um_m_per_s) / se : 0.0;
  return r;
}

}  // namespace impactfit::impact
