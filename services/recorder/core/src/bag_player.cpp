#include "svr/recorder/bag_player.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace svr::recorder {
namespace {

using Clock = std::chrono::steady_clock;
// Longest sleep before the stop predicate is polled again.
constexpr auto kStopPollPeriod = std::chrono::milliseconds(10);

}  // namespace

void PlayOptions::Validate() const {
  if (!(rate > 0) || !std::isfinite(rate)) throw std::invalid_argument("play: rate must be > 0, got " + std::to_string(rate));
  if (!(start_offset_s >= 0) || !std::isfinite(start_offset_s)) {
    throw std::invalid_argument("play: start offset must be >= 0 s, got " + std::to_string(start_offset_s));
  }
}

BagPlayer::BagPlayer(std::string path, PlayOptions options) : path_(std::move(path)), options_(std::move(options)) {
  options_.Validate();
  info_ = BagReader(path_).Info();
}

PlayStats BagPlayer::Play(const std::function<void(const BagMessage&)>& sink, const std::function<bool()>& stop,
                          const std::function<void(std::int64_t)>& on_time) {
  PlayStats stats;
  const std::int64_t skip_until_ns =
      info_.starting_time_ns + static_cast<std::int64_t>(std::llround(options_.start_offset_s * 1e9));
  do {
    BagReader reader(path_);
    reader.SetTopicFilter(options_.topics);
    const Clock::time_point start = Clock::now();
    bool first = true;
    std::int64_t first_ns = 0;
    while (auto message = reader.ReadNext()) {
      if (message->receive_time_ns < skip_until_ns) continue;
      if (first) {
        first_ns = message->receive_time_ns;
        first = false;
      }
      const auto offset = std::chrono::nanoseconds(
          static_cast<std::int64_t>(static_cast<double>(message->receive_time_ns - first_ns) / options_.rate));
      const Clock::time_point due = start + std::chrono::duration_cast<Clock::duration>(offset);
      while (Clock::now() < due) {
        if (stop()) return stats;
        std::this_thread::sleep_until(std::min(due, Clock::now() + kStopPollPeriod));
      }
      if (stop()) return stats;
      stats.lateness_ns.push_back(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - due).count());
      if (on_time) on_time(message->receive_time_ns);
      sink(*message);
      ++stats.messages;
    }
    ++stats.loops;
  } while (options_.loop && !stop());
  return stats;
}

}  // namespace svr::recorder
