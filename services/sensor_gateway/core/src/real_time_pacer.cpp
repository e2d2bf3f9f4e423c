#include "svr/gateway/real_time_pacer.h"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>

namespace svr::gateway {

Nanoseconds SteadyPacerClock::Now() { return SteadyNowNs(); }

void SteadyPacerClock::SleepUntil(Nanoseconds wall_ns) {
  std::this_thread::sleep_until(std::chrono::steady_clock::time_point(std::chrono::nanoseconds(wall_ns)));
}

void RealTimePacerConfig::Validate() const {
  if (!(std::isfinite(real_time_factor) && real_time_factor >= 0 && real_time_factor <= 100)) {
    throw std::invalid_argument("RealTimePacerConfig.real_time_factor must be in [0, 100] (0 = as fast as possible), got " +
                                std::to_string(real_time_factor));
  }
  if (!(std::isfinite(max_lag_s) && max_lag_s > 0 && max_lag_s <= 60)) {
    throw std::invalid_argument("RealTimePacerConfig.max_lag_s must be in (0, 60] s, got " + std::to_string(max_lag_s));
  }
}

RealTimePacer::RealTimePacer(const RealTimePacerConfig& config, PacerClock& clock) : config_(config), clock_(clock) {
  config_.Validate();
}

void RealTimePacer::Start(Nanoseconds sim_ns) {
  started_ = true;
  start_wall_ns_ = anchor_wall_ns_ = clock_.Now();
  start_sim_ns_ = anchor_sim_ns_ = last_sim_ns_ = sim_ns;
  stats_ = PacerStats{};
}

const PacerStats& RealTimePacer::WaitUntil(Nanoseconds sim_ns) {
  if (!started_) Start(sim_ns);
  if (sim_ns < last_sim_ns_) {
    throw std::invalid_argument("RealTimePacer::WaitUntil: simulated time went backwards from " +
                                std::to_string(last_sim_ns_) + " to " + std::to_string(sim_ns) + " ns");
  }
  last_sim_ns_ = sim_ns;
  ++stats_.waits;

  Nanoseconds now = clock_.Now();
  if (config_.real_time_factor > 0) {
    const double wall_offset = static_cast<double>(sim_ns - anchor_sim_ns_) / config_.real_time_factor;
    const Nanoseconds due = anchor_wall_ns_ + static_cast<Nanoseconds>(std::llround(wall_offset));
    stats_.lag_ns = now - due;
    if (stats_.lag_ns > stats_.max_lag_ns) stats_.max_lag_ns = stats_.lag_ns;
    if (now < due) {
      clock_.SleepUntil(due);
      ++stats_.sleeps;
      now = clock_.Now();
    } else if (stats_.lag_ns > SecondsToNs(config_.max_lag_s)) {
      ++stats_.overruns;
      stats_.dropped_ns += stats_.lag_ns;
      anchor_wall_ns_ = now;
      anchor_sim_ns_ = sim_ns;
    }
  } else {
    stats_.lag_ns = 0;
  }
  const Nanoseconds wall = now - start_wall_ns_;
  stats_.achieved_factor = wall > 0 ? static_cast<double>(sim_ns - start_sim_ns_) / static_cast<double>(wall) : 0.0;
  return stats_;
}

}  // namespace svr::gateway
