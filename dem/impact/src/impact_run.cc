#include "impactfit/impact/impact_run.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "impactfit/core/error.h"

namespace impactfit::impact {
namespace {

std::vector<dem::ParticleInit> State(const dem::Engine& engine,
                                     const std::vector<dem::ParticleInit>& init) {
  std::vector<dem::ParticleInit> out(init.size());
  for (std::size_t i = 0; i < init.size(); ++i) {
    out[i].position_m = engine.position(i);
    out[i].velocity_m_per_s = engine.velocity(i);
    out[i].radius_m = init[i].radius_m;
  }
  return out;
}

// Forwards samples, keeps f and h for the residual window, reports progress
// and takes snapshots from the engine's state.
class RunMonitor : public dem::RecordSink {
 public:
  RunMonitor(const dem::Engine& engine, const ImpactSetup& setup, double end_time_s,
             dem::RecordSink* sink, const RunCallbacks& callbacks)
      : engine_(engine), setup_(setup), end_time_s_(end_time_s), sink_(sink), cb_(callbacks),
        start_(std::chrono::steady_clock::now()),
        force_name_(std::string(kObstacleWall) + ".force") {}

  void OnSample(const dem::Sample& s) override {
    if (sink_ != nullptr) sink_->OnSample(s);
    double fx = 0, h = 0;
    for (const auto& r : s.readings) {
      if (r.name == force_name_) fx = r.value[0];
      else if (r.name == kContactHeightProbe) h = r.value[0];
    }
    t_.push_back(s.end_time_s);
    f_.push_back(fx / setup_.channel_width_m / 1000.0);
    h_.push_back(h);
    if (cb_.progress) cb_.progress(Progress(s.end_time_s));
    if (cb_.snapshot && cb_.snapshot_interval_s > 0 &&
        s.end_time_s >= static_cast<double>(next_snapshot_) * cb_.snapshot_interval_s -
                            0.5 * s.interval_s) {
      cb_.snapshot(next_snapshot_, engine_.time_s(), State(engine_, setup_.particles));
      ++next_snapshot_;
    }
  }

  RunProgress Progress(double t) const {
    RunProgress p;
    p.time_s = t;
    p.end_time_s = end_time_s_;
    p.wall_s = WallSeconds();
    p.particles = engine_.size();
    p.steps = engine_.step();
    p.ns_per_particle_step = p.steps > 0 ? 1e9 * p.wall_s / (static_cast<double>(p.particles) *
                                                             static_cast<double>(p.steps))
                                         : 0.0;
    return p;
  }
  double WallSeconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  void SnapshotStart() {
    if (cb_.snapshot && cb_.snapshot_interval_s > 0) {
      cb_.snapshot(0, 0.0, setup_.particles);
      next_snapshot_ = 1;
    }
  }

  std::vector<double> t_, f_, h_;

 private:
  const dem::Engine& engine_;
  const ImpactSetup& setup_;
  double end_time_s_;
  dem::RecordSink* sink_;
  const RunCallbacks& cb_;
  std::chrono::steady_clock::time_point start_;
  std::string force_name_;
  int next_snapshot_ = 0;
};

}  // namespace

void DepositProfile(const std::vector<dem::ParticleInit>& grains, double bin_width_m,
                    double obstacle_height_m, std::vector<double>* x_m, std::vector<double>* z_m) {
  x_m->clear();
  z_m->clear();
  double x_min = 0.0;
  bool any = false;
  // Left out: thrown over the obstacle, above its top, or non-finite (a
  // blown-up run's state).
  auto skip = [obstacle_height_m](const dem::ParticleInit& g) {
    return !(std::isfinite(g.position_m.x) && std::isfinite(g.position_m.z)) ||
           g.position_m.x > 0.0 || g.position_m.z > obstacle_height_m;
  };
  for (const auto& g : grains) {
    if (skip(g)) continue;
    x_min = any ? std::min(x_min, g.position_m.x) : g.position_m.x;
    any = true;
  }
  if (!any || !(bin_width_m > 0)) return;
  // Bins end at the obstacle: bin k covers [-(k+1) w, -k w).
  const auto bins = static_cast<std::size_t>(std::ceil(-x_min / bin_width_m + 1e-12)) + 1;
  std::vector<double> top(bins, 0.0);
  for (const auto& g : grains) {
    if (skip(g)) continue;
    const auto k = std::min(bins - 1, static_cast<std::size_t>(-g.position_m.x / bin_width_m));
    top[k] = std::max(top[k], g.position_m.z + g.radius_m);
  }
  std::size_t used = bins;
  while (used > 1 && top[used - 1] == 0.0) --used;
  for (std::size_t k = used; k-- > 0;) {
    x_m->push_back(-(static_cast<double>(k) + 0.5) * bin_width_m);
    z_m->push_back(top[k]);
  }
}

ImpactRunResult RunImpact(const scene::Scene& scene, const ImpactSettings& settings,
                          const dem::StopRules& rules, dem::RecordSink* sink,
                          const RunCallbacks& callbacks) {
  rules.Validate().ThrowIfAny();
  const ImpactSetup setup = MakeImpactSetup(scene, settings);
  ImpactRunResult r;
  r.initial = setup.particles;
  r.particles = setup.particles.size();
  r.channel_width_m = setup.channel_width_m;
  r.threads = setup.config.threads > 0 ? setup.config.threads : omp_get_max_threads();
  const std::vector<double> masses = scene.Masses_kg();
  for (std::size_t i = 0; i < masses.size(); ++i)
    r.initial_kinetic_J += 0.5 * masses[i] * settings.u0_m_per_s * settings.u0_m_per_s;

  dem::Engine engine(setup.config, setup.particles, setup.walls);
  RunMonitor monitor(engine, setup, rules.end_time_s, sink, callbacks);
  monitor.SnapshotStart();
  r.summary = engine.Run(rules, &monitor);
  r.wall_s = monitor.WallSeconds();
  const double ps = static_cast<double>(r.particles) * static_cast<double>(r.summary.steps);
  r.ns_per_particle_step = ps > 0 ? 1e9 * r.wall_s / ps : 0.0;

  r.final_state = State(engine, setup.particles);
  DepositProfile(r.final_state, scene.config.D_m, scene.config.obstacle_height_m, &r.deposit_x_m,
                 &r.deposit_z_m);

  // Residual window.
  const std::size_t n = monitor.t_.size();
  if (n > 0) {
    std::size_t first = n - std::max<std::size_t>(1, n / 10);
    if (r.summary.reason == dem::StopReason::kAtRest) {
      const double from = monitor.t_.back() - rules.at_rest_duration_s;
      first = n - 1;
      while (first > 0 && monitor.t_[first - 1] > from) --first;
    }
    double fs = 0, hs = 0;
    for (std::size_t i = first; i < n; ++i) {
      fs += monitor.f_[i];
      hs += monitor.h_[i];
    }
    const double count = static_cast<double>(n - first);
    r.f_res_kN_per_m = fs / count;
    r.h_res_m = hs / count;
    r.residual_from_s = first > 0 ? monitor.t_[first - 1] : 0.0;
    r.residual_window_s = monitor.t_.back() - r.residual_from_s;
  }
  return r;
}

}  // namespace impactfit::impact
