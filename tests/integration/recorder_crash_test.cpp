// svr_recorder killed with SIGKILL under DDS load: after `svr bag reindex` the bag opens and
// holds, in order and byte-intact, every message published earlier than the kill minus the
// flush interval (deploy/config/recorder.yaml: 100 ms) and a delivery margin; only a tail is
// lost. Several runs, each killed at a random time (the seed is printed).
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "sensor_msgs/msg/Image.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "svr/dds/node.h"
#include "svr/msgs/time.h"
#include "svr/bag/bag_reader.h"
#include "hang_watchdog.h"
#include "test_domain.h"
#include "test_process.h"

namespace svr::testing {
namespace {

using namespace std::chrono_literals;

const std::string kBin = SVR_BINARY_DIR;
const std::string kRecorder = kBin + "/services/recorder/node/svr_recorder";
const std::string kSvr = kBin + "/tools/svr/svr";

/// svr_recorder's default flush interval (BagWriterConfig, deploy/config/recorder.yaml).
constexpr auto kFlushInterval = 100ms;
/// What the at-risk window holds besides the flush interval: DDS delivery (publish to the
/// recorder's receive stamp, loopback UDP) and the writer thread's insert and COMMIT of one
/// interval's batch (~330 KB here). Delivery is a few ms at p99 (the test prints p50/p99/max
/// per run), but on a loaded 2-core CI machine single stalls of ~100 ms were measured (one
/// process descheduled), so the margin is one more flush interval.
constexpr auto kDeliveryMargin = 100ms;
constexpr int kRuns = 4;

/// The two streams: IMU-like small messages at 1 kHz and camera-like 100 KB ones at 30 Hz.
struct StreamSpec {
  const char* name;
  std::size_t payload_bytes;
  std::chrono::nanoseconds period;
  int writer_depth;  ///< keep-last depth: 2 s of messages, so DDS never drops an unacknowledged one
};
const StreamSpec kStreams[] = {{"imu", 64, 1ms, 2000}, {"camera", 100 * 1024, 33'333'333ns, 60}};

std::int64_t WallNowNs() {
  // The recorder stamps receive times with the system clock (Node::Now() without sim time).
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// The payload of message @p seq of stream @p stream: reproducible pseudo-random bytes.
std::vector<std::uint8_t> Payload(std::size_t stream, std::uint64_t seq, std::size_t bytes) {
  std::uint64_t state = seq * 0x9E3779B97F4A7C15ULL + stream + 1;
  std::vector<std::uint8_t> data(bytes);
  for (std::size_t i = 0; i < bytes; i += 8) {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);  // splitmix64
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    for (std::size_t k = 0; k < 8 && i + k < bytes; ++k) data[i + k] = static_cast<std::uint8_t>(z >> (8 * k));
  }
  return data;
}

std::uint64_t Fnv1a(const std::vector<std::uint8_t>& data) {
  std::uint64_t hash = 0xCBF29CE484222325ULL;
  for (const std::uint8_t byte : data) hash = (hash ^ byte) * 0x100000001B3ULL;
  return hash;
}

/// "seq=<n> fnv=<16 hex digits>": the sequence number and the checksum of the payload.
std::string FrameId(std::uint64_t seq, std::uint64_t fnv) {
  char text[64];
  std::snprintf(text, sizeof text, "seq=%llu fnv=%016llx", static_cast<unsigned long long>(seq),
                static_cast<unsigned long long>(fnv));
  return text;
}


/// Publishes both streams on its own thread until stopped; remembers when each went out.
class LoadPublisher {
 public:
  LoadPublisher(dds::Node& node, const std::string& prefix) {
    for (const StreamSpec& spec : kStreams) {
      topics_.push_back(prefix + spec.name);
      publishers_.push_back(node.CreatePublisher<sensor_msgs::msg::Image>(
          topics_.back(), dds::TopicQos::Sensor().WithReliable().WithDepth(spec.writer_depth)));
    }
    sent_ns_.resize(publishers_.size());
  }
  ~LoadPublisher() { Stop(); }

  bool AllMatched() const {
    return std::all_of(publishers_.begin(), publishers_.end(), [](const auto& p) { return p->MatchedReaders() > 0; });
  }
  void Start() {
    thread_ = std::thread([this] { Run(); });
  }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  const std::vector<std::string>& topics() const { return topics_; }
  /// Per stream, the wall time at which message seq was handed to DDS (index = seq).
  const std::vector<std::vector<std::int64_t>>& sent_ns() const { return sent_ns_; }
  std::uint64_t failed() const { return failed_; }

 private:
  void Run() {
    std::vector<std::chrono::steady_clock::time_point> due(publishers_.size(), std::chrono::steady_clock::now());
    sensor_msgs::msg::Image image;
    image.height(1);
    image.encoding("mono8");
    while (!stop_) {
      const auto next = *std::min_element(due.begin(), due.end());
      std::this_thread::sleep_until(next);
      for (std::size_t s = 0; s < publishers_.size() && !stop_; ++s) {
        if (std::chrono::steady_clock::now() < due[s]) continue;
        due[s] += kStreams[s].period;
        const std::uint64_t seq = sent_ns_[s].size();
        std::vector<std::uint8_t> data = Payload(s, seq, kStreams[s].payload_bytes);
        image.header().frame_id(FrameId(seq, Fnv1a(data)));
        image.width(static_cast<std::uint32_t>(data.size()));
        image.step(static_cast<std::uint32_t>(data.size()));
        image.data(std::move(data));
        const std::int64_t now = WallNowNs();
        image.header().stamp(msgs::ToTimeMsg(now));
        if (!publishers_[s]->Publish(image)) ++failed_;
        sent_ns_[s].push_back(now);
      }
    }
  }

  std::vector<std::string> topics_;
  std::vector<std::unique_ptr<dds::Publisher<sensor_msgs::msg::Image>>> publishers_;
  std::vector<std::vector<std::int64_t>> sent_ns_;  // written by the thread; read after Stop()
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> failed_{0};
  std::thread thread_;
};

/// What one stream's messages in the bag showed.
struct StreamCheck {
  std::uint64_t recorded = 0;
  std::vector<std::int64_t> delivery_ns;  ///< receive stamp - publish time, per recorded message
};

/// "p50/p99/max ms" of @p values.
std::string Percentiles(std::vector<std::int64_t> values) {
  if (values.empty()) return "-";
  std::sort(values.begin(), values.end());
  auto at = [&](double q) {
    return static_cast<double>(values[static_cast<std::size_t>(q * static_cast<double>(values.size() - 1))]) * 1e-6;
  };
  char text[64];
  std::snprintf(text, sizeof text, "%.1f/%.1f/%.1f ms", at(0.5), at(0.99), at(1.0));
  return text;
}

TEST(RecorderCrash, SigkillUnderLoadKeepsEveryMessageOlderThanTheFlushIntervalAfterReindex) {
  UsePrivateDomain();
  HangWatchdog watchdog(std::chrono::seconds(100));  // below the ctest timeout (120 s)
  unsigned seed = std::random_device{}();
  if (const char* fixed = std::getenv("SVR_CRASH_TEST_SEED")) seed = static_cast<unsigned>(std::stoul(fixed));
  std::cout << "seed " << seed << " (set SVR_CRASH_TEST_SEED to repeat)" << std::endl;
  std::mt19937 random(seed);
  std::uniform_int_distribution<int> record_ms(1000, 3000);
  const std::string profile = WriteUdpOnlyProfile(::testing::TempDir() + "/svr_recorder_crash_udp_only.xml");
  const std::int64_t at_risk_ns = std::chrono::nanoseconds(kFlushInterval + kDeliveryMargin).count();

  dds::NodeOptions options;
  options.name = "recorder_crash_publisher";
  options.heartbeat_period = 0ms;
  dds::Node node(options);
  std::uint64_t total_lost = 0;
  for (int run = 0; run < kRuns; ++run) {
    SCOPED_TRACE("run " + std::to_string(run) + ", seed " + std::to_string(seed));
    const std::string run_name = "run " + std::to_string(run) + ": ";
    watchdog.Phase(run_name + "creating the writers");
    const std::string bag = ::testing::TempDir() + "/svr_recorder_crash_bag_" + std::to_string(run);
    std::filesystem::remove_all(bag);
    // Fresh topics per run: the dead recorder of the previous run stays in this participant's
    // discovery data until its lease expires, and would match writers on the old names.
    LoadPublisher load(node, "/svr_test/crash" + std::to_string(run) + "/");

    std::vector<std::string> args = {kRecorder, "-o", bag, "--log-level", "warn"};
    args.insert(args.end(), load.topics().begin(), load.topics().end());
    ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", profile.c_str(), 1);  // for the child only
    watchdog.Phase(run_name + "starting the recorder, waiting for it to subscribe");
    ChildProcess recorder(args);
    ::unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
    // The recorder creates its readers after discovering these writers, so once the writers
    // see them matched, the readers already know the writers: nothing published from here on
    // is missed for lack of discovery.
    ASSERT_TRUE(WaitUntil([&] { return load.AllMatched(); }, 15s)) << "the recorder never subscribed";
    watchdog.Phase(run_name + "publishing");
    load.Start();
    const int record_for_ms = record_ms(random);
    std::this_thread::sleep_for(std::chrono::milliseconds(record_for_ms));
    const std::int64_t kill_ns = WallNowNs();  // just before: the recorder dies a little later
    ASSERT_EQ(::kill(recorder.pid(), SIGKILL), 0);
    watchdog.Phase(run_name + "stopping the publisher thread");
    load.Stop();
    EXPECT_EQ(recorder.Wait(5s), -1) << "the recorder should have died of the signal";
    EXPECT_EQ(load.failed(), 0U);
    ASSERT_FALSE(std::filesystem::exists(bag + "/metadata.yaml")) << "a killed recorder cannot have written it";

    watchdog.Phase(run_name + "svr bag reindex");
    const CommandResult reindex = RunCommand("timeout 60 " + kSvr + " bag reindex " + bag);
    ASSERT_EQ(reindex.exit_code, 0) << reindex.output;
    ASSERT_TRUE(std::filesystem::exists(bag + "/metadata.yaml"));
    std::smatch count;
    ASSERT_TRUE(std::regex_search(reindex.output, count, std::regex(R"(Messages: +(\d+))"))) << reindex.output;

    // Every message in the bag, per stream: the next sequence number (in order, no gap), a
    // checksum that matches, the very bytes published and the publish time as its stamp.
    watchdog.Phase(run_name + "reading the bag");
    svr::bag::BagReader reader(bag);
    std::vector<StreamCheck> checks(load.topics().size());
    sensor_msgs::msg::ImagePubSubType type;
    std::int64_t previous_receive_ns = 0;
    std::uint64_t read = 0;
    while (auto message = reader.ReadNext()) {
      ++read;
      const auto topic = std::find(load.topics().begin(), load.topics().end(), message->topic);
      ASSERT_NE(topic, load.topics().end()) << "unexpected topic " << message->topic;
      const auto s = static_cast<std::size_t>(topic - load.topics().begin());
      StreamCheck& check = checks[s];
      eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(message->serialized.size()));
      std::copy(message->serialized.begin(), message->serialized.end(), payload.data);
      payload.length = static_cast<std::uint32_t>(message->serialized.size());
      sensor_msgs::msg::Image image;
      ASSERT_TRUE(type.deserialize(&payload, &image)) << message->topic << " message " << check.recorded;
      const std::uint64_t seq = check.recorded;
      ASSERT_EQ(image.header().frame_id(), FrameId(seq, Fnv1a(image.data())))
          << message->topic << ": out of order, missing or corrupt payload";
      ASSERT_TRUE(image.data() == Payload(s, seq, kStreams[s].payload_bytes)) << message->topic << " message " << seq;
      ASSERT_LT(seq, load.sent_ns()[s].size());
      const std::int64_t sent_ns = load.sent_ns()[s][seq];
      EXPECT_EQ(msgs::ToNanoseconds(image.header().stamp()), sent_ns);
      EXPECT_GE(message->receive_time_ns, previous_receive_ns);
      previous_receive_ns = message->receive_time_ns;
      check.delivery_ns.push_back(message->receive_time_ns - sent_ns);
      ++check.recorded;
    }
    EXPECT_EQ(std::to_string(read), count[1].str()) << "metadata.yaml disagrees with the database";

    // The claim: everything published before kill - (flush interval + margin) is there.
    std::cout << "run " << run << ": killed after " << record_for_ms << " ms;";
    for (std::size_t s = 0; s < checks.size(); ++s) {
      const std::vector<std::int64_t>& sent = load.sent_ns()[s];
      const auto before_kill = static_cast<std::uint64_t>(
          std::lower_bound(sent.begin(), sent.end(), kill_ns) - sent.begin());
      const auto required = static_cast<std::uint64_t>(
          std::lower_bound(sent.begin(), sent.end(), kill_ns - at_risk_ns) - sent.begin());
      EXPECT_GE(checks[s].recorded, required)
          << load.topics()[s] << ": lost a message published "
          << static_cast<double>(kill_ns - sent[checks[s].recorded]) * 1e-6 << " ms before the kill (delivery p50/p99/max "
          << Percentiles(checks[s].delivery_ns) << ")";
      const std::uint64_t lost = before_kill - std::min(before_kill, checks[s].recorded);
      total_lost += lost;
      const double newest_ms =
          checks[s].recorded > 0 ? static_cast<double>(kill_ns - sent[checks[s].recorded - 1]) * 1e-6 : 0.0;
      std::cout << " " << kStreams[s].name << " " << checks[s].recorded << "/" << before_kill << " (lost tail " << lost
                << ", newest kept published " << newest_ms << " ms before the kill, delivery p50/p99/max "
                << Percentiles(checks[s].delivery_ns) << ");";
    }
    std::cout << std::endl;
    std::filesystem::remove_all(bag);
    watchdog.Phase(run_name + "deleting the writers");
  }
  watchdog.Phase("deleting the participant");
  // The kills really cut the recording short: the uncommitted tail is gone.
  EXPECT_GT(total_lost, 0U);
}

}  // namespace
}  // namespace svr::testing
