#include "svr/dds/timer.h"

#include <spdlog/spdlog.h>

#include <stdexcept>

#include "svr/dds/node.h"

namespace svr::dds {

namespace {
// How long one wait may block before the thread checks whether it should stop.
constexpr std::chrono::milliseconds kStopCheckPeriod{50};
}  // namespace

PeriodicTimer::PeriodicTimer(Node& node, std::string name, std::chrono::nanoseconds period,
                             std::function<void(std::int64_t due_ns)> callback)
    : node_(node), name_(std::move(name)), period_ns_(period.count()), callback_(std::move(callback)) {
  if (period_ns_ <= 0) throw std::invalid_argument("PeriodicTimer '" + name_ + "': period must be > 0");
  if (name_.empty()) throw std::invalid_argument("PeriodicTimer: name must not be empty");
  thread_ = std::thread([this] { Run(); });
}

PeriodicTimer::~PeriodicTimer() {
  stopping_ = true;
  if (thread_.joinable()) thread_.join();
}

void PeriodicTimer::Run() {
  Counter& skipped_counter = node_.GetCounter(name_ + " ticks_skipped");
  Counter& failed_counter = node_.GetCounter(name_ + " tick_failed");
  // Sim time is 0 until the first /clock sample: wait for a clock before scheduling.
  std::int64_t due = 0;
  bool scheduled = false;
  std::int64_t last_now = 0;
  while (!stopping_) {
    if (!scheduled) {
      const std::int64_t now = node_.Now();
      if (now <= 0) {
        node_.SleepUntil(1, kStopCheckPeriod);
        continue;
      }
      due = now;
      last_now = now;
      scheduled = true;
    }
    if (!node_.SleepUntil(due, kStopCheckPeriod)) continue;
    const std::int64_t now = node_.Now();
    if (now < last_now) {  // time went backwards: restart the schedule there
      scheduled = false;
      continue;
    }
    last_now = now;
    try {
      callback_(due);
    } catch (const std::exception& error) {
      failed_counter.fetch_add(1, std::memory_order_relaxed);
      spdlog::error("timer {}: tick at {} ns failed: {}", name_, due, error.what());
    }
    ticks_.fetch_add(1, std::memory_order_relaxed);
    due += period_ns_;
    const std::int64_t after = node_.Now();
    if (after >= due + period_ns_) {
      const std::int64_t missed = (after - due) / period_ns_;
      skipped_.fetch_add(static_cast<std::uint64_t>(missed), std::memory_order_relaxed);
      skipped_counter.fetch_add(static_cast<std::uint64_t>(missed), std::memory_order_relaxed);
      due += missed * period_ns_;
    }
  }
}

}  // namespace svr::dds
