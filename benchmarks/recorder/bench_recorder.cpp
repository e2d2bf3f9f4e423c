// Recorder benchmark: svr_recorder (the product, as a child process) records what this process
// publishes, reliable with deep enough histories, for two loads — the closed-loop set and a
// stress set of four VGA cameras plus the lidar — and the bag afterwards says how much arrived.
// Then the recorded closed-loop bag is played with svr::bag::BagPlayer (what `svr bag
// play` runs) into a no-op sink and into DDS raw publishers recorded by a second svr_recorder,
// and the play lateness is reported; --lateness-csv writes every played message's lateness
// and publish time, to see where the tail comes from (start-up, one topic, the machine).
//
//   svr_bench_recorder [--seconds 10] [--runs 3] [--spin-ms 0.5] [--write-docs docs/benchmarks.md]
//                      [--lateness-csv /tmp/lateness.csv]
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "svr/base/cli.h"
#include "child_process.h"
#include "docs_section.h"
#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/Image.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/base/time.h"
#include "svr/dds/node.h"
#include "svr/dds/topic_names.h"
#include "svr/dds/topics.h"
#include "svr/dds/type_registry.h"
#include "svr/msgs/pointcloud2.h"
#include "svr/bag/bag_player.h"
#include "svr/bag/bag_publisher.h"
#include "svr/bag/bag_reader.h"
#include "svr_msgs/msg/DriveCommand.h"
#include "svr_msgs/msg/DriveStatus.h"
#include "svr_msgs/msg/Heartbeat.h"

namespace {

namespace fs = std::filesystem;
namespace topics = svr::dds::topics;
using Clock = std::chrono::steady_clock;

/// The issue's target: at least this much recorded with zero loss.
constexpr double kTargetMBps = 100.0;
/// And `svr bag play` hands messages over at most this late at p99.
constexpr double kTargetPlayP99Ms = 1.0;
/// `svr bag play`'s settings (tools/svr/bag_commands.cpp).
constexpr std::size_t kOwnThreadMinBytes = svr::bag::PlayOptions::kLargeMessageBytes;
constexpr int kRealtimePriority = svr::bag::PlayOptions::kDefaultRealtimePriority;
/// Lidar as the sim gateway publishes it: Spinning16-like, 28800 points of 22 bytes
/// (svr::msgs::ToPointCloud2: x y z intensity ring time).
constexpr std::size_t kLidarPoints = 28800;

/// One stream: a serialized template whose header stamp is rewritten per message.
struct Stream {
  std::string topic;
  std::string ros_type;
  double rate_hz = 0;
  svr::dds::RawMessage message;
  std::uint64_t published = 0;
  std::uint64_t failed = 0;
  std::uint64_t recorded = 0;
};

template <class Msg>
std::vector<std::uint8_t> Serialize(Msg& message) {
  const auto& registry = svr::dds::TypeRegistry::Instance();
  auto type = registry.MakeTypeSupport(*registry.FindByCppType(typeid(Msg)));
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type->getSerializedSizeProvider(&message)());
  if (!type->serialize(&message, &payload)) throw std::runtime_error("cannot serialize a template message");
  return std::vector<std::uint8_t>(payload.data, payload.data + payload.length);
}

template <class Msg>
Stream MakeStream(const std::string& topic, const std::string& ros_type, double rate_hz, Msg message) {
  Stream stream;
  stream.topic = topic;
  stream.ros_type = ros_type;
  stream.rate_hz = rate_hz;
  message.header().frame_id("bench");
  stream.message.bytes = Serialize(message);
  return stream;
}

std::vector<std::uint8_t> RandomBytes(std::size_t n, std::mt19937& random) {
  std::vector<std::uint8_t> bytes(n);
  for (auto& b : bytes) b = static_cast<std::uint8_t>(random());
  return bytes;
}

sensor_msgs::msg::Image Rgb8(std::uint32_t width, std::uint32_t height, std::mt19937& random) {
  sensor_msgs::msg::Image image;
  image.width(width);
  image.height(height);
  image.encoding("rgb8");
  image.step(width * 3);
  image.data(RandomBytes(static_cast<std::size_t>(width) * height * 3, random));
  return image;
}

sensor_msgs::msg::PointCloud2 Lidar(std::mt19937& random) {
  std::uniform_real_distribution<float> coordinate(-30, 30);
  std::vector<svr::msgs::LidarPoint> points(kLidarPoints);
  for (auto& p : points) p.position = Eigen::Vector3f(coordinate(random), coordinate(random), coordinate(random));
  return svr::msgs::ToPointCloud2(points, std_msgs::msg::Header{});
}

/// The closed-loop set: what the sim gateway and the policy put on the wire.
std::vector<Stream> ClosedLoopSet() {
  std::mt19937 random(1);
  std::vector<Stream> set;
  sensor_msgs::msg::Imu imu;
  imu.linear_acceleration().z(9.81);
  set.push_back(MakeStream(topics::kRealImu, "sensor_msgs/msg/Imu", 200, imu));
  set.push_back(MakeStream(topics::kRealLidar, "sensor_msgs/msg/PointCloud2", 20, Lidar(random)));
  set.push_back(MakeStream(topics::kRealCameraImage, "sensor_msgs/msg/Image", 15, Rgb8(320, 240, random)));
  set.push_back(MakeStream(topics::kRealWheelOdom, "nav_msgs/msg/Odometry", 50, nav_msgs::msg::Odometry{}));
  set.push_back(MakeStream(topics::kDriveCommand, "svr_msgs/msg/DriveCommand", 50, svr_msgs::msg::DriveCommand{}));
  set.push_back(MakeStream(topics::kDriveStatus, "svr_msgs/msg/DriveStatus", 50, svr_msgs::msg::DriveStatus{}));
  return set;
}

/// The stress set: four VGA rgb8 cameras at 30 Hz and the lidar.
std::vector<Stream> StressSet() {
  std::mt19937 random(2);
  std::vector<Stream> set;
  for (int i = 0; i < 4; ++i) {
    set.push_back(MakeStream("/svr/bench/camera_" + std::to_string(i) + "/image", "sensor_msgs/msg/Image", 30,
                             Rgb8(640, 480, random)));
  }
  set.push_back(MakeStream(topics::kRealLidar, "sensor_msgs/msg/PointCloud2", 20, Lidar(random)));
  return set;
}

/// Rewrites the header stamp (the first field of every message here: after the 4-byte
/// encapsulation, int32 sec and uint32 nanosec), so each message is distinct.
void Stamp(svr::dds::RawMessage& message, std::int64_t ns) {
  const auto sec = static_cast<std::int32_t>(ns / 1'000'000'000LL);
  const auto nanosec = static_cast<std::uint32_t>(ns % 1'000'000'000LL);
  std::memcpy(message.bytes.data() + 4, &sec, 4);
  std::memcpy(message.bytes.data() + 8, &nanosec, 4);
}

/// The recorder's heartbeat counters (services/recorder/node/recorder_node.cpp).
class RecorderWatch {
 public:
  explicit RecorderWatch(svr::dds::Node& node)
      : subscription_(node.CreateSubscription<svr_msgs::msg::Heartbeat>(
            topics::kHeartbeat, svr::dds::QosOf(topics::kHeartbeat),
            [this](const svr_msgs::msg::Heartbeat& beat, const svr::dds::MessageInfo&) {
              if (beat.node() != "svr_recorder") return;
              std::lock_guard<std::mutex> lock(mutex_);
              for (const auto& counter : beat.counters()) {
                counters_[counter.name()] = counter.value();
                if (counter.name() == "recorder messages_written") ++beats_;
                if (counter.name() == "recorder queue_depth") max_queue_ = std::max(max_queue_, counter.value());
              }
            })) {}
  std::uint64_t Get(const std::string& name) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto found = counters_.find(name);
    return found == counters_.end() ? 0 : found->second;
  }
  /// The sum of the counters "<topic> <what>" over @p topics (the node's per-reader counts:
  /// "received", and "lost" = Fast DDS's sample-lost status).
  std::uint64_t Sum(const std::vector<Stream>& topics, const std::string& what) const {
    std::uint64_t sum = 0;
    for (const Stream& stream : topics) sum += Get(stream.topic + " " + what);
    return sum;
  }
  std::uint64_t beats() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return beats_;
  }
  std::uint64_t max_queue_depth() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return max_queue_;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::uint64_t> counters_;
  std::uint64_t max_queue_ = 0;
  std::uint64_t beats_ = 0;
  std::unique_ptr<svr::dds::Subscription> subscription_;
};

struct LoadResult {
  std::string name;
  double target_mbps = 0;  ///< the rate this load must be recorded at without loss; 0 = only zero loss
  std::vector<Stream> streams;
  double seconds = 0;           ///< publishing wall time
  double offered_bytes = 0;
  std::uint64_t published = 0;
  std::uint64_t recorded = 0;
  std::uint64_t dropped_queue_full = 0;  ///< recorder heartbeat
  std::uint64_t dds_received = 0;        ///< recorder heartbeat: its readers' "<topic> received"
  std::uint64_t dds_lost = 0;            ///< recorder heartbeat: its readers' "<topic> lost" (sample lost)
  std::uint64_t max_queue_depth = 0;     ///< recorder heartbeat, sampled once a second
  double drain_s = -1;                   ///< after the last publish until the recorder had written all; -1 never
  int recorder_exit = -1;
  std::uint64_t bag_bytes = 0;
  double bag_span_s = 0;  ///< first to last receive time
  double recorded_bytes = 0;
};

/// Records @p streams for @p seconds into @p bag with svr_recorder.
LoadResult RecordLoad(const std::string& name, double target_mbps, std::vector<Stream> streams,
                      double seconds, const std::string& bag, svr::dds::Node& node) {
  LoadResult result;
  result.name = name;
  result.target_mbps = target_mbps;
  fs::remove_all(bag);
  RecorderWatch watch(node);
  std::vector<std::unique_ptr<svr::dds::Publisher<svr::dds::RawMessage>>> publishers;
  std::vector<std::string> args = {std::string(SVR_BINARY_DIR) + "/services/recorder/node/svr_recorder", "-o", bag,
                                   "--log-level", "warn"};
  for (const Stream& stream : streams) {
    // Reliable, keep-last one second of messages (at least 10): DDS itself drops nothing
    // unless the recorder falls a whole second behind.
    const int depth = std::max(10, static_cast<int>(stream.rate_hz));
    publishers.push_back(node.CreateRawPublisher(stream.topic, *svr::dds::DdsTypeNameFromRos(stream.ros_type),
                                                 svr::dds::TopicQos::Sensor().WithReliable().WithDepth(depth)));
    args.push_back(stream.topic);
  }
  const std::string log = bag + ".log";
  const pid_t recorder = svr::bench::SpawnLogged(args, log);
  const auto give_up = Clock::now() + std::chrono::seconds(30);
  auto all_matched = [&] {
    return std::all_of(publishers.begin(), publishers.end(), [](const auto& p) { return p->MatchedReaders() > 0; });
  };
  while (!all_matched() && Clock::now() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (!all_matched()) {
    svr::bench::StopChild(recorder);
    throw std::runtime_error("svr_recorder did not subscribe to every topic within 30 s (log " + log + ")");
  }
  std::cerr << name << ": recording " << seconds << " s into " << bag << " (recorder log " << log << ")\n";

  // One thread publishes every stream on its schedule; a late message goes out at once.
  const Clock::time_point start = Clock::now();
  const Clock::time_point end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  std::vector<Clock::time_point> due(streams.size(), start);
  for (;;) {
    const std::size_t s = static_cast<std::size_t>(std::min_element(due.begin(), due.end()) - due.begin());
    if (due[s] >= end) break;
    std::this_thread::sleep_until(due[s]);
    Stream& stream = streams[s];
    Stamp(stream.message, svr::SystemNowNs());
    if (publishers[s]->Publish(stream.message)) {
      ++stream.published;
      result.offered_bytes += static_cast<double>(stream.message.bytes.size());
    } else {
      ++stream.failed;
    }
    due[s] += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / stream.rate_hz));
  }
  const Clock::time_point published_at = Clock::now();
  result.seconds = std::chrono::duration<double>(published_at - start).count();
  for (const Stream& stream : streams) result.published += stream.published;

  // Until the recorder reports everything written (heartbeat once a second) or 5 s of no news.
  std::uint64_t last_written = 0;
  Clock::time_point last_progress = Clock::now();
  while (Clock::now() - last_progress < std::chrono::seconds(5)) {
    const std::uint64_t written = watch.Get("recorder messages_written");
    if (written + watch.Get("recorder dropped_queue_full") >= result.published) {
      result.drain_s = std::chrono::duration<double>(Clock::now() - published_at).count();
      break;
    }
    if (written != last_written) last_progress = Clock::now();
    last_written = written;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // One more heartbeat, so the reader counters are current.
  const std::uint64_t beats = watch.beats();
  const auto beat_deadline = Clock::now() + std::chrono::seconds(3);
  while (watch.beats() < beats + 2 && Clock::now() < beat_deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  result.dropped_queue_full = watch.Get("recorder dropped_queue_full");
  result.dds_received = watch.Sum(streams, "received");
  result.dds_lost = watch.Sum(streams, "lost");
  result.max_queue_depth = watch.max_queue_depth();
  result.recorder_exit = svr::bench::StopChild(recorder);
  publishers.clear();

  svr::bag::BagReader reader(bag);
  const svr::bag::BagInfo info = reader.Info();
  result.bag_bytes = info.size_bytes;
  result.bag_span_s = static_cast<double>(info.duration_ns) * 1e-9;
  for (Stream& stream : streams) {
    for (const auto& [topic, count] : info.topics) {
      if (topic.name == stream.topic) stream.recorded = count;
    }
    result.recorded += stream.recorded;
    // Recorded messages carry the RTPS padding to 4 bytes.
    result.recorded_bytes += static_cast<double>(stream.recorded * ((stream.message.bytes.size() + 3) / 4 * 4));
  }
  result.streams = std::move(streams);
  return result;
}

struct Lateness {
  std::string sink;
  int runs = 1;
  std::uint64_t messages = 0;  ///< over all runs
  std::uint64_t received = 0;  ///< by the second recorder, over all runs (DDS sink only)
  std::string sink_call;       ///< p50/p99/max of the sink's own duration (DDS sink only)
  double p50_ms = 0;           ///< of every run's messages together
  double p99_ms = 0;
  double max_ms = 0;
  std::vector<double> run_p99_ms;  ///< each run's own p99 (several runs only)
  /// The issue's measure: |played gap - recorded gap| between consecutive messages of one
  /// topic, i.e. the change of lateness from one to the next ("p50 / p99 / max" ms, every
  /// run together; "-" where the topics are not known), and each run's p99.
  std::string gap_deviation;
  double gap_p99_ms = -1;
  std::vector<double> run_gap_p99_ms;
  std::vector<double> load_1min;   ///< 1-minute load average when each run ended
  /// Per topic: (topic, lateness "p50 / p99 / max" ms, sink call "p50 / p99 / max" ms) (DDS sinks only).
  std::vector<std::tuple<std::string, std::string, std::string>> per_topic;
};

double LoadAverage1Min() {
  double load[3] = {0, 0, 0};
  return ::getloadavg(load, 3) < 1 ? -1 : load[0];
}

std::string Milliseconds(std::vector<std::int64_t> ns) {
  if (ns.empty()) return "-";
  std::sort(ns.begin(), ns.end());
  auto at = [&](double q) { return static_cast<double>(ns[static_cast<std::size_t>(q * static_cast<double>(ns.size() - 1))]) * 1e-6; };
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << at(0.5) << " / " << at(0.99) << " / " << at(1.0);
  return out.str();
}

Lateness Summarize(const std::string& sink, std::vector<std::int64_t> lateness) {
  Lateness out;
  out.sink = sink;
  out.messages = lateness.size();
  std::sort(lateness.begin(), lateness.end());
  auto at = [&](double q) {
    return lateness.empty() ? 0.0
                            : static_cast<double>(lateness[static_cast<std::size_t>(q * static_cast<double>(lateness.size() - 1))]) * 1e-6;
  };
  out.p50_ms = at(0.5);
  out.p99_ms = at(0.99);
  out.max_ms = at(1.0);
  out.load_1min = {LoadAverage1Min()};
  return out;
}

/// |lateness[i] - lateness[i-1]| of consecutive messages of each topic: how far each played
/// gap is from the recorded one (the schedule keeps the recorded gaps exactly).
std::vector<std::int64_t> GapDeviations(const std::map<std::string, std::vector<std::int64_t>>& lateness_by_topic) {
  std::vector<std::int64_t> out;
  for (const auto& [topic, ns] : lateness_by_topic) {
    for (std::size_t i = 1; i < ns.size(); ++i) out.push_back(std::abs(ns[i] - ns[i - 1]));
  }
  return out;
}

double P99Ms(std::vector<std::int64_t> ns) {
  if (ns.empty()) return -1;
  std::sort(ns.begin(), ns.end());
  return static_cast<double>(ns[static_cast<std::size_t>(0.99 * static_cast<double>(ns.size() - 1))]) * 1e-6;
}

/// @p lateness_ns (PlayStats, in the bag's order) split by topic: the bag read again says
/// which topic each entry is.
std::map<std::string, std::vector<std::int64_t>> LatenessByTopic(const std::string& bag,
                                                                 const std::vector<std::int64_t>& lateness_ns) {
  std::map<std::string, std::vector<std::int64_t>> by_topic;
  svr::bag::BagReader reader(bag);
  for (const std::int64_t late : lateness_ns) {
    const auto message = reader.ReadNext();
    if (!message) break;
    by_topic[message->topic].push_back(late);
  }
  return by_topic;
}

/// Appends one row per played message to @p csv (if any): the mode, the run, the message's
/// place in the bag, its topic, its time in the bag and its lateness, for looking at where the
/// tail of the lateness comes from (start-up, bursts, one topic).
void AppendLatenessCsv(std::ostream* csv, const std::string& mode, int run, const std::string& bag,
                       const std::vector<std::int64_t>& lateness_ns,
                       const std::map<std::pair<std::string, std::int64_t>, std::int64_t>& sink_ns_by_message = {}) {
  if (csv == nullptr) return;
  svr::bag::BagReader reader(bag);
  std::int64_t first_ns = -1;
  for (std::size_t i = 0; i < lateness_ns.size(); ++i) {
    const auto message = reader.ReadNext();
    if (!message) break;
    if (first_ns < 0) first_ns = message->receive_time_ns;
    *csv << '"' << mode << "\"," << run << ',' << i << ',' << message->topic << ','
         << std::fixed << std::setprecision(3) << static_cast<double>(message->receive_time_ns - first_ns) * 1e-6 << ','
         << static_cast<double>(lateness_ns[i]) * 1e-3 << ',';
    const auto sink = sink_ns_by_message.find({message->topic, message->receive_time_ns});
    if (sink != sink_ns_by_message.end()) *csv << static_cast<double>(sink->second) * 1e-3;
    *csv << '\n';
  }
}

/// One play of the bag into DDS: everything measured, in the bag's order where it matters.
struct DdsRun {
  std::string sink;
  std::vector<std::int64_t> lateness_ns;
  std::vector<std::int64_t> sink_ns;
  std::map<std::string, std::vector<std::int64_t>> lateness_by_topic;
  std::map<std::string, std::vector<std::int64_t>> sink_by_topic;
  std::uint64_t received = 0;
  double load_1min = -1;
};

/// The runs of one play mode, pooled: percentiles over all their messages, plus each run's p99.
Lateness Pool(const std::vector<DdsRun>& runs) {
  std::vector<std::int64_t> lateness;
  std::vector<std::int64_t> sink;
  std::map<std::string, std::vector<std::int64_t>> lateness_by_topic;
  std::map<std::string, std::vector<std::int64_t>> sink_by_topic;
  std::uint64_t received = 0;
  for (const DdsRun& run : runs) {
    lateness.insert(lateness.end(), run.lateness_ns.begin(), run.lateness_ns.end());
    sink.insert(sink.end(), run.sink_ns.begin(), run.sink_ns.end());
    for (const auto& [topic, ns] : run.lateness_by_topic) {
      lateness_by_topic[topic].insert(lateness_by_topic[topic].end(), ns.begin(), ns.end());
    }
    for (const auto& [topic, ns] : run.sink_by_topic) {
      sink_by_topic[topic].insert(sink_by_topic[topic].end(), ns.begin(), ns.end());
    }
    received += run.received;
  }
  Lateness out = Summarize(runs.front().sink, lateness);
  out.runs = static_cast<int>(runs.size());
  out.received = received;
  out.sink_call = Milliseconds(sink);
  out.load_1min.clear();
  std::vector<std::int64_t> gaps;
  for (const DdsRun& run : runs) {
    out.run_p99_ms.push_back(Summarize("", run.lateness_ns).p99_ms);
    out.load_1min.push_back(run.load_1min);
    const std::vector<std::int64_t> run_gaps = GapDeviations(run.lateness_by_topic);
    out.run_gap_p99_ms.push_back(P99Ms(run_gaps));
    gaps.insert(gaps.end(), run_gaps.begin(), run_gaps.end());
  }
  out.gap_deviation = Milliseconds(gaps);
  out.gap_p99_ms = P99Ms(gaps);
  for (const auto& [topic, ns] : lateness_by_topic) {
    out.per_topic.emplace_back(topic, Milliseconds(ns), Milliseconds(sink_by_topic[topic]));
  }
  return out;
}

enum class Wait { kSleep, kSleepThenYield, kSleepThenBusyWait, kSleepThenBusyWaitFifo };

/// The machine's floor for a player: how late a thread waiting for @p n deadlines 5 ms apart
/// (the IMU period) is, with no bag and no sink. kSleep: std::this_thread::sleep_until;
/// otherwise sleep until @p spin_s before, then yield (the player before) or busy-wait
/// (BagPlayer's wait) until the deadline; kSleepThenBusyWaitFifo on a thread under SCHED_FIFO
/// kRealtimePriority.
Lateness TimerBaseline(int n, Wait wait, double spin_s) {
  const auto spin = wait == Wait::kSleep ? Clock::duration(0)
                                         : std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(spin_s));
  std::vector<std::int64_t> late;
  std::string fifo_error;
  auto wait_for_deadlines = [&] {
    if (wait == Wait::kSleepThenBusyWaitFifo) {
      sched_param param{};
      param.sched_priority = kRealtimePriority;
      const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
      if (rc != 0) fifo_error = std::strerror(rc);
    }
    Clock::time_point due = Clock::now();
    for (int i = 0; i < n; ++i) {
      due += std::chrono::milliseconds(5);
      std::this_thread::sleep_until(due - spin);
      while (Clock::now() < due) {
        if (wait == Wait::kSleepThenYield) std::this_thread::yield();
      }
      late.push_back(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - due).count());
    }
  };
  std::thread(wait_for_deadlines).join();  // a thread of its own: the policy goes with it
  std::ostringstream spin_text;
  spin_text << spin_s * 1e3 << " ms";
  std::string name = "timer baseline: `sleep_until`, no bag, no sink";
  if (wait == Wait::kSleepThenYield) name = "timer baseline: sleep until " + spin_text.str() + " before, then `yield`, no bag, no sink";
  if (wait == Wait::kSleepThenBusyWait || wait == Wait::kSleepThenBusyWaitFifo) {
    name = "timer baseline: sleep until " + spin_text.str() + " before, then busy-wait (the player's wait)";
  }
  if (wait == Wait::kSleepThenBusyWaitFifo) {
    name += fifo_error.empty() ? ", SCHED_FIFO " + std::to_string(kRealtimePriority) : ", SCHED_FIFO refused: " + fifo_error;
  }
  if (wait == Wait::kSleepThenBusyWait || wait == Wait::kSleepThenBusyWaitFifo) name += ", no bag, no sink";
  Lateness out = Summarize(name, late);
  const std::vector<std::int64_t> gaps = GapDeviations({{"timer", late}});
  out.gap_deviation = Milliseconds(gaps);
  out.gap_p99_ms = P99Ms(gaps);
  return out;
}


/// Plays @p bag into DDS raw publishers (as `svr bag play` does) that a second svr_recorder
/// records into @p copy; one publishing thread, or `svr bag play`'s: a thread of its own for
/// each topic with messages of 64 KiB or more.
DdsRun PlayIntoDds(const std::string& bag, const std::string& copy, bool large_own_thread, double spin_s,
                   int realtime_priority, svr::dds::Node& node, std::ostream* csv, int run_index) {
  svr::bag::PlayOptions options;
  options.spin_s = spin_s;
  options.realtime_priority = realtime_priority;
  options.own_thread_min_bytes = large_own_thread ? kOwnThreadMinBytes : 0;
  svr::bag::BagPlayer player(bag, options);
  fs::remove_all(copy);
  std::vector<std::string> args = {std::string(SVR_BINARY_DIR) + "/services/recorder/node/svr_recorder", "-o", copy,
                                   "--log-level", "warn"};
  // As `svr bag play` publishes (svr::bag::BagPublisher), for a bag recorded from reliable writers.
  std::map<std::string, svr::bag::PublishRoute> routes;
  for (const auto& [topic, count] : player.info().topics) {
    routes[topic.name] = {topic.name, svr::dds::TopicQos::State().WithReliable().WithDepth(100)};
    args.push_back(topic.name);
  }
  auto publisher = std::make_unique<svr::bag::BagPublisher>(node, player.info(), routes, player.own_thread_topics());
  const pid_t recorder = svr::bench::SpawnLogged(args, copy + ".log");
  const auto give_up = Clock::now() + std::chrono::seconds(30);
  auto all_matched = [&] { return publisher->AllMatched(); };
  while (!all_matched() && Clock::now() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (!all_matched()) {
    svr::bench::StopChild(recorder);
    throw std::runtime_error("the second svr_recorder did not subscribe within 30 s");
  }
  std::cerr << "play: " << bag << " into DDS raw publishers (" << (large_own_thread ? "large topics on threads of their own" : "one thread")
            << "), recorded by svr_recorder into " << copy << "\n";
  std::mutex sink_mutex;
  std::vector<std::int64_t> sink_ns;
  std::map<std::string, std::vector<std::int64_t>> sink_ns_by_topic;
  std::map<std::pair<std::string, std::int64_t>, std::int64_t> sink_ns_by_message;
  const auto stats = player.Play(
      [&](const svr::bag::BagMessage& message) {
        const std::int64_t begin = svr::SteadyNowNs();
        publisher->Publish(message);
        const std::int64_t took = svr::SteadyNowNs() - begin;
        std::lock_guard<std::mutex> lock(sink_mutex);
        sink_ns.push_back(took);
        sink_ns_by_topic[message.topic].push_back(took);
        if (csv != nullptr) sink_ns_by_message[{message.topic, message.receive_time_ns}] = took;
      },
      [] { return false; });
  const double load = LoadAverage1Min();
  std::this_thread::sleep_for(std::chrono::seconds(2));  // reliable readers acknowledge the last samples
  svr::bench::StopChild(recorder);
  const std::uint64_t failed = publisher->failed();
  publisher.reset();
  std::string name = "DDS raw publishers, one thread";
  if (large_own_thread && realtime_priority == 0) {
    name = "DDS raw publishers, large topics on threads of their own (`svr bag play --realtime-priority 0`)";
  }
  if (realtime_priority > 0) {
    name = "DDS raw publishers, large topics on threads of their own, " +
           (stats.realtime ? "SCHED_FIFO " + std::to_string(realtime_priority) + " (`svr bag play`: its default where permitted)"
                           : "SCHED_FIFO refused: " + stats.realtime_error);
  }
  DdsRun run;
  run.sink = name + " -> svr_recorder";
  run.lateness_ns = stats.lateness_ns;
  run.sink_ns = std::move(sink_ns);
  run.sink_by_topic = std::move(sink_ns_by_topic);
  run.load_1min = load;
  run.received = svr::bag::BagReader(copy).Info().message_count;
  run.lateness_by_topic = LatenessByTopic(bag, stats.lateness_ns);
  AppendLatenessCsv(csv, name, run_index, bag, stats.lateness_ns, sink_ns_by_message);
  if (failed > 0) std::cerr << "play: " << failed << " publishes failed\n";
  return run;
}

/// Plays @p bag into nothing, then into DDS raw publishers that a second svr_recorder records.
/// The timer baselines, the no-op sink, then @p runs rounds of the three DDS modes (one thread,
/// large topics on threads of their own, the same with SCHED_FIFO), interleaved so that a
/// change of the machine's load affects every mode alike.
std::vector<Lateness> PlayBag(const std::string& bag, const std::string& copy, double spin_s, int runs,
                              svr::dds::Node& node, std::ostream* csv) {
  // As `svr bag play` does (tools/svr/bag_commands.cpp): megabyte copies stay on the heap.
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
  std::vector<Lateness> results;
  results.push_back(TimerBaseline(1000, Wait::kSleep, spin_s));
  results.push_back(TimerBaseline(1000, Wait::kSleepThenYield, spin_s));
  results.push_back(TimerBaseline(1000, Wait::kSleepThenBusyWait, spin_s));
  results.push_back(TimerBaseline(1000, Wait::kSleepThenBusyWaitFifo, spin_s));
  {
    svr::bag::PlayOptions options;
    options.spin_s = spin_s;
    svr::bag::BagPlayer player(bag, options);
    std::cerr << "play: " << bag << " into a no-op sink\n";
    const auto stats = player.Play([](const svr::bag::BagMessage&) {}, [] { return false; });
    Lateness noop = Summarize("no-op sink (one thread)", stats.lateness_ns);
    const std::vector<std::int64_t> gaps = GapDeviations(LatenessByTopic(bag, stats.lateness_ns));
    noop.gap_deviation = Milliseconds(gaps);
    noop.gap_p99_ms = P99Ms(gaps);
    AppendLatenessCsv(csv, noop.sink, 0, bag, stats.lateness_ns);
    results.push_back(noop);
  }
  std::vector<DdsRun> one_thread;
  std::vector<DdsRun> own_threads;
  std::vector<DdsRun> realtime;
  for (int run = 0; run < runs; ++run) {
    one_thread.push_back(PlayIntoDds(bag, copy, false, spin_s, 0, node, csv, run));
    own_threads.push_back(PlayIntoDds(bag, copy, true, spin_s, 0, node, csv, run));
    realtime.push_back(PlayIntoDds(bag, copy, true, spin_s, kRealtimePriority, node, csv, run));
  }
  results.push_back(Pool(one_thread));
  results.push_back(Pool(own_threads));
  results.push_back(Pool(realtime));
  return results;
}

std::string Mb(double bytes) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1) << bytes / 1e6 << " MB";
  return out.str();
}

std::string Render(const std::vector<LoadResult>& loads, const std::vector<Lateness>& play, double seconds,
                   double spin_ms, const std::string& command) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(2);
  const std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  out << "## Recorder\n\n";
  out << "`svr_recorder` (the executable, default configuration: one transaction per 100 ms, WAL) as a child "
         "process records what the benchmark publishes for " << seconds
      << " s: raw CDR samples of the real types through `Node::CreateRawPublisher`, reliable, keep-last one second "
         "of messages, one publishing thread, header stamp rewritten per message, shared-memory transport (one "
         "machine). *Recorded* is counted in the bag afterwards (`BagReader::Info()`, from the database); *lost* is "
         "published - recorded; *reader received / lost* are the recorder's per-topic reader counters `<topic> "
         "received` and `<topic> lost` (Fast DDS's sample-lost status: the writer's history moved on before the "
         "recorder got the sample), summed; *dropped* and *queue* are its heartbeat counters `recorder "
         "dropped_queue_full` and the largest `recorder queue_depth` seen (sampled once a second); *drain* is how long "
         "after the last publish the heartbeat showed every message written (heartbeat granularity, 1 s); *write MB/s* "
         "is recorded payload bytes over the bag's span of receive times. The bag is on /tmp (ext4 on the VM's "
         "virtual disk; SQLite `synchronous=NORMAL`, so the page cache absorbs the writes).\n\n";
  double load[3] = {0, 0, 0};
  if (::getloadavg(load, 3) < 1) load[0] = -1;
  out << "Command: `" << command << "` (from the repository root) on " << date << ", `nproc` = "
      << std::thread::hardware_concurrency() << ", shared machine (1-minute load average " << load[0]
      << " when the run ended).\n\n";
  out << "| load | offered MB/s | offered msgs/s | published | recorded | lost | reader received / lost (DDS) "
         "| dropped (queue full) | max queue | drain | bag size | write MB/s | target |\n";
  out << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const LoadResult& load : loads) {
    const double offered = load.offered_bytes / load.seconds / 1e6;
    const double write = load.bag_span_s > 0 ? load.recorded_bytes / load.bag_span_s / 1e6 : 0;
    const std::uint64_t lost = load.published - std::min(load.published, load.recorded);
    const bool met = lost == 0 && write >= load.target_mbps;
    std::ostringstream target;
    target << std::setprecision(0) << std::fixed;
    if (load.target_mbps > 0) target << ">= " << load.target_mbps << " MB/s, ";
    target << "zero loss: ";
    out << "| " << load.name << " | " << offered << " | " << static_cast<double>(load.published) / load.seconds << " | "
        << load.published << " | " << load.recorded << " | " << lost << " | " << load.dds_received << " / "
        << load.dds_lost << " | " << load.dropped_queue_full << " | "
        << load.max_queue_depth << " | " << (load.drain_s < 0 ? std::string("never") : [&] {
             std::ostringstream d;
             d << std::fixed << std::setprecision(1) << load.drain_s << " s";
             return d.str();
           }())
        << " | " << Mb(static_cast<double>(load.bag_bytes)) << " | " << write << " | "
        << target.str() << (met ? "met" : (lost == 0 ? "not met (rate)" : "not met (loss)"))
        << (load.recorder_exit == 0 ? "" : ", recorder exit " + std::to_string(load.recorder_exit)) << " |\n";
  }
  out << "\nPer stream (recorded / published, each run):\n\n| load | topic | type | size | rate Hz | recorded / "
         "published |\n|---|---|---|---|---|---|\n";
  for (std::size_t first = 0; first < loads.size();) {
    // The runs of one load are adjacent and carry the same streams.
    const std::string base = loads[first].name.substr(0, loads[first].name.find(" #"));
    std::size_t end = first;
    while (end < loads.size() && loads[end].name.substr(0, loads[end].name.find(" #")) == base) ++end;
    for (std::size_t s = 0; s < loads[first].streams.size(); ++s) {
      const Stream& stream = loads[first].streams[s];
      out << "| " << base << " | `" << stream.topic << "` | " << stream.ros_type << " | " << stream.message.bytes.size()
          << " B | " << std::setprecision(0) << stream.rate_hz << std::setprecision(2) << " |";
      for (std::size_t r = first; r < end; ++r) {
        out << (r == first ? " " : ", ") << loads[r].streams[s].recorded << " / " << loads[r].streams[s].published;
      }
      out << " |\n";
    }
    first = end;
  }
  out << "\nPlay timing: the recorded closed-loop bag played at rate 1 by `svr::bag::BagPlayer` (what `svr bag "
         "play` runs); lateness is how long after its schedule each message was handed to the sink "
         "(`PlayStats::lateness_ns`: from its scheduled time to the sink call, the same definition for every row). "
         "With DDS the sink publishes every message (reliable, keep-last 100) to a second `svr_recorder`, which "
         "records the copy (the process keeps megabyte buffers on the heap, as `svr bag play` does: `mallopt`); *sink "
         "call* is how long each publish took. Each DDS mode is played once per run, the "
         "modes interleaved (so a change of the machine's load hits all three alike); p50 / p99 / max are over every "
         "run's messages together, *p99 of each run* is each run's own. *One thread* hands every message over in the "
         "bag's order, so a slow publish (a 634 KB cloud) makes the messages of other topics due meanwhile late; with "
         "*large topics on threads of their own* (`PlayOptions::own_thread_min_bytes` = 64 KiB, what `svr bag play` "
         "uses) the cloud and the image are each published by a thread of their own, on their own copy of the "
         "schedule from the same clock, from a second DDS participant (a participant sends one message at a time, "
         "and a 634 KB cloud is one shared-memory message), and the small topics share the first thread, so a big "
         "publish delays only its own topic's next message. The *SCHED_FIFO* row runs the same with the player's "
         "threads at real-time priority (`PlayOptions::realtime_priority` = 10: the small topics' thread at 10, the "
         "large topics' at 9), which is what `svr bag play` does by default where the process may (root, "
         "CAP_SYS_NICE or an RLIMIT_RTPRIO; this machine's root may), so other processes neither delay their "
         "wake-up nor preempt them while they publish. Every thread waits by sleeping until "
      << spin_ms << " ms before each message and busy-waiting for the rest (`PlayOptions::spin_s`, `--spin-ms`); "
         "each play's schedule starts 50 ms after it begins (`PlayOptions::lead_s`), so that its threads are "
         "waiting when the first messages are due. "
         "The timer baselines are the floor for such waits (1000 deadlines 5 ms apart, no bag): "
         "plain `sleep_until`, sleep + `yield` (the wait of the player before, there with 2 ms: a yielding thread "
         "hands the core to any "
         "runnable task, so it is late as soon as the machine is busy), the player's sleep + busy-wait, and the "
         "same under SCHED_FIFO 10 (what is left is the virtual machine's: a vCPU that the host does not run, "
         "which no priority inside the machine changes). What a "
         "play row shows above the baselines is the player's and the sink's own cost. *load* is the 1-minute load average "
         "when the row's run ended (the machine has "
      << std::thread::hardware_concurrency()
      << " cores and is shared with other engineers' builds and benchmarks, which this container does not see as "
         "processes, only as load).\n\n";
  out << "*Gap deviation* is the issue's measure: for consecutive messages of one topic, |played gap - recorded gap| "
         "(the schedule keeps the recorded gaps, so it is the change of lateness from one message of the topic to "
         "the next); the target is judged on it. Lateness, against the absolute schedule, is the stricter measure: "
         "a player that is late by the same amount throughout keeps every gap.\n\n";
  out << "| sink | runs | messages | recorded copy | lateness p50 ms | p99 ms | max ms | p99 of each run ms | gap deviation "
         "p50 / p99 / max ms | gap deviation p99 of each run ms | sink call p50 / p99 / max ms | load (each run) | target: "
         "gap deviation p99 < "
      << kTargetPlayP99Ms << " ms |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  auto list = [](const std::vector<double>& values, int precision) {
    if (values.empty()) return std::string("-");
    std::ostringstream text;
    text << std::fixed << std::setprecision(precision);
    for (std::size_t i = 0; i < values.size(); ++i) text << (i ? ", " : "") << values[i];
    return text.str();
  };
  for (const Lateness& l : play) {
    const auto runs_met = std::count_if(l.run_gap_p99_ms.begin(), l.run_gap_p99_ms.end(),
                                        [](double p99) { return p99 >= 0 && p99 < kTargetPlayP99Ms; });
    std::ostringstream target;
    if (l.gap_p99_ms < 0) {
      target << "-";
    } else {
      target << (l.gap_p99_ms < kTargetPlayP99Ms ? "met" : "not met");
      if (l.run_gap_p99_ms.size() > 1) target << " (" << runs_met << " of " << l.run_gap_p99_ms.size() << " runs)";
    }
    out << "| " << l.sink << " | " << l.runs << " | " << l.messages << " | "
        << (l.received > 0 ? std::to_string(l.received) + "/" + std::to_string(l.messages) : std::string("-")) << " | "
        << std::setprecision(3) << l.p50_ms << " | " << l.p99_ms << " | " << l.max_ms << std::setprecision(2) << " | "
        << list(l.run_p99_ms, 3) << " | " << (l.gap_deviation.empty() ? "-" : l.gap_deviation) << " | "
        << list(l.run_gap_p99_ms, 3) << " | " << (l.sink_call.empty() ? "-" : l.sink_call) << " | " << list(l.load_1min, 2)
        << " | " << target.str() << " |\n";
  }
  std::vector<const Lateness*> dds;
  for (const Lateness& l : play) {
    if (!l.per_topic.empty()) dds.push_back(&l);
  }
  if (!dds.empty()) {
    out << "\nPer topic with the DDS sink (every run together), lateness and sink call, p50 / p99 / max ms:\n\n| topic | size |";
    for (const Lateness* l : dds) {
      const std::string mode = l->sink.find("SCHED_FIFO") != std::string::npos ? "own threads + SCHED_FIFO"
                               : l->sink.find("of their own") != std::string::npos ? "large topics own threads"
                                                                                   : "one thread";
      out << " lateness, " << mode << " | sink call, " << mode << " |";
    }
    out << "\n|---|---|";
    for (std::size_t i = 0; i < dds.size(); ++i) out << "---|---|";
    out << "\n";
    std::map<std::string, std::size_t> sizes;
    for (const Stream& stream : ClosedLoopSet()) sizes[stream.topic] = stream.message.bytes.size();
    for (const auto& entry : dds.front()->per_topic) {
      const std::string& topic = std::get<0>(entry);
      out << "| `" << topic << "` | " << sizes[topic] << " B |";
      for (const Lateness* l : dds) {
        const auto found = std::find_if(l->per_topic.begin(), l->per_topic.end(),
                                        [&](const auto& e) { return std::get<0>(e) == topic; });
        if (found == l->per_topic.end()) {
          out << " - | - |";
        } else {
          out << " " << std::get<1>(*found) << " | " << std::get<2>(*found) << " |";
        }
      }
      out << "\n";
    }
  }
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"svr_bench_recorder: svr_recorder throughput and loss under load, and bag play timing"};
  double seconds = 10;
  std::string docs;
  std::string scratch = "/tmp";
  std::vector<std::string> which = {"closed-loop", "stress"};
  int runs = 3;
  app.add_option("--seconds", seconds, "publishing time per load")->check(CLI::Range(1.0, 600.0));
  app.add_option("--runs", runs, "runs of each load and of each DDS play mode (the machine is shared: runs differ)")
      ->check(CLI::Range(1, 20));
  app.add_option("--loads", which, "closed-loop and/or stress (play timing needs closed-loop)");
  app.add_option("--scratch", scratch, "folder for the bags (deleted afterwards)");
  app.add_option("--write-docs", docs, "rewrite the '## Recorder' section of this markdown file");
  double spin_ms = 0.5;
  app.add_option("--spin-ms", spin_ms, "PlayOptions::spin_s of the play runs, ms (svr bag play: its default)")
      ->check(CLI::Range(0.0, 100.0));
  std::string lateness_csv;
  app.add_option("--lateness-csv", lateness_csv,
                 "write every played message's lateness here (mode, run, index, topic, bag time ms, lateness us, sink call us)");
  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;
  const std::string stem = scratch + "/svr_bench_recorder_" + std::to_string(::getpid());
  try {
    if (!docs.empty()) svr::bench::CheckDocsWritable(docs);
    std::mt19937 random(static_cast<unsigned>(::getpid()));
    ::setenv("SVR_DOMAIN_ID", std::to_string(100 + random() % 100).c_str(), 1);
    svr::dds::NodeOptions options;
    options.name = "svr_bench_recorder";
    options.heartbeat_period = std::chrono::milliseconds(0);
    svr::dds::Node node(options);

    std::vector<LoadResult> loads;
    auto wanted = [&](const char* load) { return std::find(which.begin(), which.end(), load) != which.end(); };
    auto name = [&](const char* load, int run) {
      return std::string(load) + (runs > 1 ? " #" + std::to_string(run + 1) : "");
    };
    for (int run = 0; run < runs && wanted("closed-loop"); ++run) {
      // The first run's bag is played below.
      const std::string bag = stem + (run == 0 ? "_closed_loop" : "_closed_loop_again");
      loads.push_back(RecordLoad(name("closed-loop set", run), 0, ClosedLoopSet(), seconds, bag, node));
      if (run > 0) fs::remove_all(bag);
    }
    for (int run = 0; run < runs && wanted("stress"); ++run) {
      loads.push_back(RecordLoad(name("stress set", run), kTargetMBps, StressSet(), seconds, stem + "_stress", node));
      fs::remove_all(stem + "_stress");  // 1.2 GB for 10 s
    }
    std::vector<Lateness> play;
    std::ofstream csv;
    if (!lateness_csv.empty()) {
      csv.open(lateness_csv);
      if (!csv) throw std::runtime_error("cannot write " + lateness_csv);
      csv << "mode,run,index,topic,bag_time_ms,lateness_us,sink_us\n";
    }
    if (wanted("closed-loop")) {
      play = PlayBag(stem + "_closed_loop", stem + "_replayed", spin_ms * 1e-3, runs, node,
                     lateness_csv.empty() ? nullptr : &csv);
    }
    for (const char* suffix : {"_closed_loop", "_closed_loop_again", "_stress", "_replayed"}) {
      fs::remove_all(stem + suffix);
      fs::remove(stem + suffix + ".log");  // the recorders' logs; kept when something failed
    }

    const std::string table = Render(loads, play, seconds, spin_ms, svr::bench::CommandLine(argc, argv));
    std::cout << table;
    if (!docs.empty()) svr::bench::WriteDocsSection(docs, table);
  } catch (const std::exception& error) {
    for (const char* suffix : {"_closed_loop", "_closed_loop_again", "_stress", "_replayed"}) fs::remove_all(stem + suffix);
    std::cerr << "svr_bench_recorder: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
