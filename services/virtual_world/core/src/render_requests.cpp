#include "svr/virtual_world/render_requests.h"

namespace svr::virtual_world {

void RenderRequests::Request(Sensor sensor, std::int64_t t_ns) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::optional<std::int64_t>& slot = sensor == Sensor::kLidar ? pending_.lidar_ns : pending_.camera_ns;
    if (slot) ++superseded_;
    slot = t_ns;
  }
  wake_.notify_one();
}

std::optional<RenderRequests::Batch> RenderRequests::Wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  wake_.wait(lock, [&] { return stopped_ || pending_.lidar_ns || pending_.camera_ns; });
  if (stopped_) return std::nullopt;
  Batch batch;
  std::swap(batch, pending_);
  return batch;
}

void RenderRequests::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopped_ = true;
  }
  wake_.notify_all();
}

std::uint64_t RenderRequests::superseded() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return superseded_;
}

bool HeldClockDetector::Held(std::uint64_t ticks, std::int64_t wall_ns) {
  if (!ticks_seen_ || ticks != *ticks_seen_) {
    ticks_seen_ = ticks;
    last_change_ns_ = wall_ns;
    return false;
  }
  if (wall_ns - last_change_ns_ <= after_ns_) return false;
  last_change_ns_ = wall_ns;
  return true;
}

}  // namespace svr::virtual_world
