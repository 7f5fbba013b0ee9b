// The public Engine (engine.h): owns its EngineCore (engine_core.h) and
// forwards every call to it.
#include "impactfit/dem/engine.h"

#include "engine_core.h"

namespace impactfit::dem {

std::string_view ToString(StopReason reason) {
  switch (reason) {
    case StopReason::kTimeLimit:
      return "time limit";
    case StopReason::kAtRest:
      return "at rest";
    case StopReason::kBlowUp:
      return "blow-up";
  }
  return "?";
}

Engine::Engine(const EngineConfig& config, const std::vector<ParticleInit>& particles,
               const std::vector<Wall>& walls)
    : core_(std::make_unique<EngineCore>(config, particles, walls)) {}

Engine::~Engine() = default;

RunSummary Engine::Run(const StopRules& rules, RecordSink* sink) { return core_->Run(rules, sink); }
StepStatus Engine::Advance(std::int64_t steps) { return core_->Advance(steps, nullptr); }
StepStatus Engine::Advance(std::int64_t steps, const std::function<void()>& after_step) {
  return core_->Advance(steps, after_step);
}

double Engine::time_step_s() const { return core_->time_step_s(); }
double Engine::shortest_contact_duration_s() const { return core_->shortest_contact_duration_s(); }
double Engine::steps_per_contact() const { return core_->steps_per_contact(); }
double Engine::mean_diameter_m() const { return core_->mean_diameter_m(); }
double Engine::time_s() const { return core_->time_s(); }
std::int64_t Engine::step() const { return core_->step(); }
std::size_t Engine::size() const { return core_->size(); }
Vec3 Engine::position(std::size_t id) const { return core_->position(id); }
Vec3 Engine::velocity(std::size_t id) const { return core_->velocity(id); }
Vec3 Engine::force(std::size_t id) const { return core_->force(id); }
const EnergyAudit& Engine::energy() const { return core_->energy(); }
Vec3 Engine::wall_force_N(std::size_t wall) const { return core_->wall_force_N(wall); }
std::int64_t Engine::contacts() const { return core_->contacts(); }
double Engine::contacts_per_particle() const { return core_->contacts_per_particle(); }
std::size_t Engine::neighbour_pairs() const { return core_->neighbour_pairs(); }
std::int64_t Engine::neighbour_rebuilds() const { return core_->neighbour_rebuilds(); }
bool Engine::vector_pair_selection() const { return core_->vector_pair_selection(); }
std::int64_t Engine::reorders() const { return core_->reorders(); }
const PhaseTimes& Engine::phase_times() const { return core_->phase_times(); }
const std::vector<std::size_t>& Engine::pair_block_bounds() const { return core_->pair_block_bounds(); }
const std::vector<std::size_t>& Engine::gather_block_bounds() const { return core_->gather_block_bounds(); }
double Engine::bytes_per_particle() const { return core_->bytes_per_particle(); }

}  // namespace impactfit::dem
