#include "svr/virtual_world/scenario_session.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "svr/scenario/route.h"

namespace svr::virtual_world {
namespace {

double CheckedMinProgress(double min_progress_m) {
  if (!(min_progress_m >= 0) || !std::isfinite(min_progress_m)) {
    throw std::invalid_argument("ScenarioSession: min_progress_m must be >= 0 and finite, got " +
                                std::to_string(min_progress_m));
  }
  return min_progress_m;
}

double CheckedProgressPeriod(double progress_period_s) {
  if (!(progress_period_s > 0) || !std::isfinite(progress_period_s)) {
    throw std::invalid_argument("ScenarioSession: progress_period_s must be > 0 and finite, got " +
                                std::to_string(progress_period_s));
  }
  return progress_period_s;
}

}  // namespace

vehicle::VehicleState PlanarStateOf(const PoseSample& pose) {
  vehicle::VehicleState state;
  state.x = pose.p_virtual_base.x();
  state.y = pose.p_virtual_base.y();
  state.yaw = pose.Yaw();
  state.speed = pose.v_virtual_base.x() * std::cos(state.yaw) + pose.v_virtual_base.y() * std::sin(state.yaw);
  return state;
}

ScenarioSession::ScenarioSession(const VirtualWorldConfig& world_config, double min_progress_m,
                                 double progress_period_s)
    : world_(world_config),
      monitor_(world_.twin(), scenario::Route(world_.twin(), world_.scenario().ego.route, world_.scenario().ego.start),
               world_config.ego),
      min_progress_m_(CheckedMinProgress(min_progress_m)),
      progress_period_s_(CheckedProgressPeriod(progress_period_s)) {}

std::optional<StepResult> ScenarioSession::Tick(std::int64_t t_ns, const std::optional<PoseSample>& ego) {
  if (world_.status().phase == ScenarioPhase::kFinished) return std::nullopt;
  if (last_tick_ns_ && t_ns <= *last_tick_ns_) return std::nullopt;
  StepResult step = world_.Step(t_ns, ego);
  if (step.phase != ScenarioPhase::kWaitingForEgo && ego) {
    vehicle::VehicleState ego_state = PlanarStateOf(*ego);
    ego_state.t = world_.status().time_s;
    monitor_.Update(world_.status().time_s, ego_state, world_.runner());
  }
  if (step.phase == ScenarioPhase::kFinished && !final_outcome_) final_outcome_ = monitor_.Outcome(min_progress_m_);
  if (step.phase != ScenarioPhase::kWaitingForEgo) last_tick_ns_ = t_ns;
  return step;
}

scenario::EpisodeOutcome ScenarioSession::CurrentOutcome() const { return monitor_.Outcome(min_progress_m_); }

bool ScenarioSession::TakeProgressLine() {
  const ScenarioStatus& status = world_.status();
  if (status.phase != ScenarioPhase::kRunning || status.time_s < next_progress_line_s_) return false;
  next_progress_line_s_ = status.time_s + progress_period_s_;
  return true;
}

}  // namespace svr::virtual_world
