#include "svr/recorder/bag_player.h"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace svr::recorder {
namespace {

using Clock = std::chrono::steady_clock;
// Longest sleep before the stop predicate is polled again.
constexpr auto kStopPollPeriod = std::chrono::milliseconds(10);

// Sleeps until `due`, the last `spin` of it by yielding instead of sleeping: a sleeping thread
// wakes up to a few milliseconds late on a loaded machine (timer slack and scheduling), a
// yielding one within microseconds. Returns false if `stop` asked to stop.
bool WaitFor(Clock::time_point due, Clock::duration spin, const std::function<bool()>& stop) {
  while (Clock::now() < due - spin) {
    if (stop()) return false;
    std::this_thread::sleep_until(std::min(due - spin, Clock::now() + kStopPollPeriod));
  }
  while (Clock::now() < due) std::this_thread::yield();
  return !stop();
}

}  // namespace

void PlayOptions::Validate() const {
  if (!(rate > 0) || !std::isfinite(rate)) throw std::invalid_argument("play: rate must be > 0, got " + std::to_string(rate));
  if (!(spin_s >= 0 && spin_s <= 0.1)) throw std::invalid_argument("play: spin must be in [0, 0.1] s, got " + std::to_string(spin_s));
  if (!(start_offset_s >= 0) || !std::isfinite(start_offset_s)) {
    throw std::invalid_argument("play: start offset must be >= 0 s, got " + std::to_string(start_offset_s));
  }
}

BagPlayer::BagPlayer(std::string path, PlayOptions options) : path_(std::move(path)), options_(std::move(options)) {
  options_.Validate();
  info_ = BagReader(path_).Info();
}

namespace {

/// Reads a bag on its own thread, a bounded distance ahead of the player: SQLite reads and
/// the copies of megabyte messages then happen while the player waits, not after a deadline.
class Prefetcher {
 public:
  Prefetcher(const std::string& path, const std::vector<std::string>& topics) : reader_(path) {
    reader_.SetTopicFilter(topics);
    thread_ = std::thread([this] { Run(); });
  }
  ~Prefetcher() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
  Prefetcher(const Prefetcher&) = delete;
  Prefetcher& operator=(const Prefetcher&) = delete;

  /// The next message, nullopt at the end of the bag. Rethrows a read error.
  std::optional<BagMessage> Next() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return !queue_.empty() || done_; });
    if (queue_.empty()) {
      if (error_) std::rethrow_exception(error_);
      return std::nullopt;
    }
    BagMessage message = std::move(queue_.front());
    queue_.pop_front();
    queued_bytes_ -= message.serialized.size();
    changed_.notify_all();
    return message;
  }

 private:
  // Ahead by at most this many messages or bytes (a few camera frames and scans).
  static constexpr std::size_t kMaxMessages = 256;
  static constexpr std::size_t kMaxBytes = 64u << 20;

  void Run() {
    try {
      while (auto message = reader_.ReadNext()) {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] {
          return stopping_ || (queue_.size() < kMaxMessages && queued_bytes_ < kMaxBytes);
        });
        if (stopping_) break;
        queued_bytes_ += message->serialized.size();
        queue_.push_back(std::move(*message));
        changed_.notify_all();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
    changed_.notify_all();
  }

  BagReader reader_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<BagMessage> queue_;
  std::size_t queued_bytes_ = 0;
  bool done_ = false;
  bool stopping_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace

PlayStats BagPlayer::Play(const std::function<void(const BagMessage&)>& sink, const std::function<bool()>& stop,
                          const std::function<void(std::int64_t)>& on_time) {
  PlayStats stats;
  const std::int64_t skip_until_ns =
      info_.starting_time_ns + static_cast<std::int64_t>(std::llround(options_.start_offset_s * 1e9));
  const auto spin = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.spin_s));
  do {
    Prefetcher reader(path_, options_.topics);
    const Clock::time_point start = Clock::now();
    bool first = true;
    std::int64_t first_ns = 0;
    while (auto message = reader.Next()) {
      if (message->receive_time_ns < skip_until_ns) continue;
      if (first) {
        first_ns = message->receive_time_ns;
        first = false;
      }
      const auto offset = std::chrono::nanoseconds(
          static_cast<std::int64_t>(static_cast<double>(message->receive_time_ns - first_ns) / options_.rate));
      const Clock::time_point due = start + std::chrono::duration_cast<Clock::duration>(offset);
      if (!WaitFor(due, spin, stop)) return stats;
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
