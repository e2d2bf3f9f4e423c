#include "svr/bag/bag_player.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>

namespace svr::bag {
namespace {

using Clock = std::chrono::steady_clock;
// Longest sleep before the stop predicate is polled again.
constexpr auto kStopPollPeriod = std::chrono::milliseconds(10);

// Tells the core that this is a busy-wait loop (saves power, frees the sibling hyperthread).
inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield" ::: "memory");  // the instruction hint, not sched_yield()
#endif
}

// Sleeps until `spin` before `due`, then busy-waits for the rest: a sleeping thread wakes up
// to a few milliseconds late on a loaded machine (timer slack and scheduling), and so does
// one that calls sched_yield() in a loop, since that hands the core to any runnable task (the
// timer baselines of docs/benchmarks.md, "Recorder", compare the three). Returns false if
// `stop` asked to stop.
bool WaitFor(Clock::time_point due, Clock::duration spin, const std::function<bool()>& stop) {
  while (Clock::now() < due - spin) {
    if (stop()) return false;
    std::this_thread::sleep_until(std::min(due - spin, Clock::now() + kStopPollPeriod));
  }
  while (Clock::now() < due) CpuRelax();
  return !stop();
}

/// Puts the calling thread under SCHED_FIFO at @p priority for its lifetime (or until
/// destroyed), then restores its previous policy. ok() says whether it took effect.
class RealtimeScope {
 public:
  explicit RealtimeScope(int priority) {
    if (priority <= 0) return;
    if (pthread_getschedparam(pthread_self(), &old_policy_, &old_param_) != 0) {
      error_ = "pthread_getschedparam failed";
      return;
    }
    sched_param param{};
    param.sched_priority = priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (rc != 0) {
      error_ = std::string("SCHED_FIFO priority ") + std::to_string(priority) + ": " + std::strerror(rc);
      return;
    }
    applied_ = true;
  }
  ~RealtimeScope() {
    if (applied_) pthread_setschedparam(pthread_self(), old_policy_, &old_param_);
  }
  RealtimeScope(const RealtimeScope&) = delete;
  RealtimeScope& operator=(const RealtimeScope&) = delete;
  bool applied() const { return applied_; }
  const std::string& error() const { return error_; }

 private:
  bool applied_ = false;
  std::string error_;
  int old_policy_ = SCHED_OTHER;
  sched_param old_param_{};
};

/// A message with its place in the schedule.
struct Scheduled {
  BagMessage message;
  Clock::time_point due;
  std::uint64_t sequence = 0;  ///< position in the bag's order within the pass
};

/// One pass over the bag. A reader thread reads it a bounded distance ahead of the schedule
/// (SQLite reads and the copies of megabyte messages then happen while the lanes wait, not
/// after a deadline), computes each message's due time and queues it on its topic's lane.
/// Each lane is drained by one thread, in the bag's order. The bound is on all lanes
/// together; the reader queues in time order, so the lane holding the earliest queued
/// message always makes progress and the bound cannot deadlock.
class Pass {
 public:
  Pass(const std::string& path, const PlayOptions& options, std::map<std::string, std::size_t> lane_of,
       std::size_t lanes, std::int64_t skip_until_ns)
      : reader_(path),
        rate_(options.rate),
        earliest_origin_(Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.lead_s))),
        lane_of_(std::move(lane_of)),
        lanes_(lanes),
        skip_until_ns_(skip_until_ns) {
    reader_.SetTopicFilter(options.topics);
    thread_ = std::thread([this] { Read(); });
  }
  ~Pass() {
    Abort();
    thread_.join();
  }
  Pass(const Pass&) = delete;
  Pass& operator=(const Pass&) = delete;

  /// The next message of @p lane; nullopt at the end of the bag (or a read error) once the
  /// lane is empty, or at once after Abort(). @p stop is polled while waiting; when it returns
  /// true the pass is aborted.
  std::optional<Scheduled> Next(std::size_t lane, const std::function<bool()>& stop) {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      if (aborted_) return std::nullopt;
      std::deque<Scheduled>& queue = lanes_[lane].queue;
      if (!queue.empty()) {
        Scheduled item = std::move(queue.front());
        queue.pop_front();
        --queued_messages_;
        queued_bytes_ -= item.message.serialized.size();
        space_.notify_one();
        return item;
      }
      if (done_) return std::nullopt;
      lanes_[lane].ready.wait_for(lock, kStopPollPeriod);
      lock.unlock();
      const bool stopping = stop();
      lock.lock();
      if (stopping) {
        AbortLocked();
        return std::nullopt;
      }
    }
  }

  /// Ends the pass: the reader stops, Next() returns nullopt on every lane.
  void Abort() {
    std::lock_guard<std::mutex> lock(mutex_);
    AbortLocked();
  }

  /// True once Abort() was called (or a stop seen by Next()).
  bool aborted() const { return aborted_.load(); }

  /// The reader's error, once every lane returned nullopt.
  std::exception_ptr read_error() {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_;
  }

 private:
  static constexpr std::size_t kMaxMessages = 256;
  static constexpr std::size_t kMaxBytes = 64u << 20;

  struct Lane {
    std::deque<Scheduled> queue;
    std::condition_variable ready;
  };

  void AbortLocked() {
    aborted_ = true;
    space_.notify_all();
    for (Lane& lane : lanes_) lane.ready.notify_all();
  }

  void Read() {
    try {
      bool first = true;
      std::int64_t first_ns = 0;
      Clock::time_point origin;
      std::uint64_t sequence = 0;
      while (auto message = reader_.ReadNext()) {
        if (message->receive_time_ns < skip_until_ns_) continue;
        if (first) {
          // The schedule starts when its first message is in hand, and not before the lead.
          first_ns = message->receive_time_ns;
          origin = std::max(Clock::now(), earliest_origin_);
          first = false;
        }
        const auto offset = std::chrono::nanoseconds(
            static_cast<std::int64_t>(static_cast<double>(message->receive_time_ns - first_ns) / rate_));
        const auto lane = lane_of_.find(message->topic);
        const std::size_t index = lane == lane_of_.end() ? 0 : lane->second;
        const std::size_t bytes = message->serialized.size();
        std::unique_lock<std::mutex> lock(mutex_);
        space_.wait(lock, [&] { return aborted_ || (queued_messages_ < kMaxMessages && queued_bytes_ < kMaxBytes); });
        if (aborted_) break;
        lanes_[index].queue.push_back(
            Scheduled{std::move(*message), origin + std::chrono::duration_cast<Clock::duration>(offset), sequence++});
        ++queued_messages_;
        queued_bytes_ += bytes;
        lanes_[index].ready.notify_one();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
    for (Lane& lane : lanes_) lane.ready.notify_all();
  }

  BagReader reader_;
  const double rate_;
  const Clock::time_point earliest_origin_;
  const std::map<std::string, std::size_t> lane_of_;
  std::mutex mutex_;
  std::condition_variable space_;
  std::vector<Lane> lanes_;
  std::size_t queued_messages_ = 0;
  std::size_t queued_bytes_ = 0;
  const std::int64_t skip_until_ns_;
  bool done_ = false;
  std::atomic<bool> aborted_{false};  // written under mutex_, read without it by aborted()
  std::exception_ptr error_;
  std::thread thread_;
};

/// Serializes on_time calls and keeps the times they pass on from going backwards.
class ClockGate {
 public:
  void Tick(std::int64_t bag_time_ns, const std::function<void(std::int64_t)>& on_time) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (any_ && bag_time_ns < last_ns_) return;
    any_ = true;
    last_ns_ = bag_time_ns;
    on_time(bag_time_ns);
  }

 private:
  std::mutex mutex_;
  bool any_ = false;
  std::int64_t last_ns_ = 0;
};

}  // namespace

std::string RealtimePriorityRefusal(int priority) {
  std::string error;
  std::thread([&] { error = RealtimeScope(priority).error(); }).join();
  return error;
}

void PlayOptions::Validate() const {
  if (!(rate > 0) || !std::isfinite(rate)) throw std::invalid_argument("play: rate must be > 0, got " + std::to_string(rate));
  if (!(spin_s >= 0 && spin_s <= 0.1)) throw std::invalid_argument("play: spin must be in [0, 0.1] s, got " + std::to_string(spin_s));
  if (!(start_offset_s >= 0) || !std::isfinite(start_offset_s)) {
    throw std::invalid_argument("play: start offset must be >= 0 s, got " + std::to_string(start_offset_s));
  }
  if (!(lead_s >= 0 && lead_s <= 10)) throw std::invalid_argument("play: lead must be in [0, 10] s, got " + std::to_string(lead_s));
  if (realtime_priority < 0 || realtime_priority > 99) {
    throw std::invalid_argument("play: realtime priority must be in [0, 99] (0 = off), got " +
                                std::to_string(realtime_priority));
  }
}

BagPlayer::BagPlayer(std::string path, PlayOptions options) : path_(std::move(path)), options_(std::move(options)) {
  options_.Validate();
  BagReader reader(path_);
  info_ = reader.Info();
  if (options_.own_thread_min_bytes > 0) {
    // Lane 0 (the caller's thread) for the small topics, one more per large topic.
    for (const auto& [topic, bytes] : reader.LargestMessageBytes()) {
      const bool selected = options_.topics.empty() ||
                            std::find(options_.topics.begin(), options_.topics.end(), topic) != options_.topics.end();
      if (selected && bytes >= options_.own_thread_min_bytes) lane_of_.emplace(topic, lanes_++);
    }
  }
}

std::vector<std::string> BagPlayer::own_thread_topics() const {
  std::vector<std::string> topics;
  for (const auto& [topic, lane] : lane_of_) topics.push_back(topic);
  return topics;
}

PlayStats BagPlayer::Play(const std::function<void(const BagMessage&)>& sink, const std::function<bool()>& stop,
                          const std::function<void(std::int64_t)>& on_time) {
  PlayStats stats;
  const std::int64_t skip_until_ns =
      info_.starting_time_ns + static_cast<std::int64_t>(std::llround(options_.start_offset_s * 1e9));
  const auto spin = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.spin_s));

  // Once any thread saw stop() return true, every thread stops.
  std::atomic<bool> stopped{false};
  const std::function<bool()> should_stop = [&] {
    if (stopped.load()) return true;
    if (!stop()) return false;
    stopped.store(true);
    return true;
  };

  do {
    Pass pass(path_, options_, lane_of_, lanes_, skip_until_ns);
    ClockGate clock;  // per pass: a loop starts the bag's time over
    std::vector<std::vector<std::pair<std::uint64_t, std::int64_t>>> lateness(lanes_);  // (sequence, ns) per lane
    std::mutex error_mutex;
    std::exception_ptr sink_error;

    // A lane also ends its wait when another lane aborted the pass (a sink error).
    const std::function<bool()> lane_stop = [&] { return pass.aborted() || should_stop(); };
    std::atomic<std::size_t> realtime_lanes{0};
    std::mutex realtime_mutex;
    std::string realtime_error;
    auto run_lane = [&](std::size_t lane) {
      // The small topics' lane (0) above the large ones' (PlayOptions::realtime_priority).
      const int priority = lane == 0 || options_.realtime_priority <= 1 ? options_.realtime_priority
                                                                        : options_.realtime_priority - 1;
      const RealtimeScope realtime(priority);
      if (realtime.applied()) {
        ++realtime_lanes;
      } else if (!realtime.error().empty()) {
        std::lock_guard<std::mutex> lock(realtime_mutex);
        realtime_error = realtime.error();
      }
      try {
        while (auto item = pass.Next(lane, should_stop)) {
          if (!WaitFor(item->due, spin, lane_stop)) break;
          lateness[lane].emplace_back(item->sequence,
                                      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - item->due).count());
          if (on_time) clock.Tick(item->message.receive_time_ns, on_time);
          sink(item->message);
        }
      } catch (...) {
        {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!sink_error) sink_error = std::current_exception();
        }
        pass.Abort();  // the other lanes stop too
      }
      if (stopped.load()) pass.Abort();
    };

    std::vector<std::thread> threads;
    try {
      for (std::size_t lane = 1; lane < lanes_; ++lane) threads.emplace_back(run_lane, lane);
    } catch (...) {  // no thread: stop those that started before rethrowing
      pass.Abort();
      for (std::thread& thread : threads) thread.join();
      throw;
    }
    run_lane(0);  // the small topics on the calling thread
    for (std::thread& thread : threads) thread.join();

    std::vector<std::pair<std::uint64_t, std::int64_t>> merged;
    for (auto& lane : lateness) merged.insert(merged.end(), lane.begin(), lane.end());
    std::sort(merged.begin(), merged.end());
    for (const auto& [sequence, ns] : merged) stats.lateness_ns.push_back(ns);
    stats.messages += merged.size();
    stats.realtime = options_.realtime_priority > 0 && realtime_lanes.load() == lanes_;
    stats.realtime_error = realtime_error;

    if (sink_error) std::rethrow_exception(sink_error);
    if (stopped.load()) return stats;
    if (const std::exception_ptr error = pass.read_error()) std::rethrow_exception(error);
    ++stats.loops;
  } while (options_.loop && !should_stop());
  return stats;
}

}  // namespace svr::bag
