#include "replay_source.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "conversions.h"
#include "svr/dds/topic_names.h"
#include "svr/dds/topics.h"
#include "svr/gateway/replay_routes.h"

namespace svr::gateway {
namespace {

// How often Run waits for the stop after the end of the bag.
constexpr std::chrono::milliseconds kStopPollPeriod{50};

}  // namespace

ReplaySource::ReplaySource(dds::Node& node, const ReplaySourceConfig& config, const Ros2TopicMap& robot_topics)
    : node_(node) {
  // Opened once for the bag's topics, then again to play only the routed ones.
  player_ = std::make_unique<bag::BagPlayer>(config.bag, bag::PlayOptions{});
  const ReplayRouting routing = RouteReplayTopics(player_->info(), robot_topics, config.ground_truth);
  std::map<std::string, bag::PublishRoute> routes;  // bag topic -> SVR topic
  for (const ReplayRoute& route : routing.routes) {
    if (!dds::DdsTypeNameFromRos(route.type)) {
      throw std::invalid_argument("replay: topic " + route.bag_topic + " has type '" + route.type + "'");
    }
    routes[route.bag_topic] = {route.svr_topic, dds::QosOf(route.svr_topic)};
    spdlog::info("replay: {} ({} messages) -> {}", route.bag_topic, route.message_count, route.svr_topic);
  }
  for (const std::string& topic : routing.skipped) spdlog::info("replay: {} is not the robot's, not replayed", topic);
  if (routing.routes.empty()) {
    throw std::invalid_argument("replay: bag " + config.bag + " has no robot sensor topic (" + robot_topics.imu +
                                ", /svr/real/..., ...)");
  }
  const bag::PlayOptions options = ReplayPlayOptions(config, routing);
  player_ = std::make_unique<bag::BagPlayer>(config.bag, options);
  const std::vector<std::string> own_thread = player_->own_thread_topics();
  publisher_ = std::make_unique<bag::BagPublisher>(node_, player_->info(), routes, own_thread, "_replay_large");
  for (const std::string& topic : own_thread) {
    spdlog::info("replay: {} from a thread and a DDS participant of its own (large messages)", topic);
  }
  const std::string refusal = bag::RealtimePriorityRefusal(options.realtime_priority);
  if (!refusal.empty()) {
    spdlog::warn("replay: real-time priority {} refused ({}): playing with the normal scheduler, whose wake-ups are "
                 "late by milliseconds on a busy machine (the shipped unit has RestrictRealtime=yes: a drop-in with "
                 "RestrictRealtime=no and LimitRTPRIO={} allows it; replay.realtime_priority: 0 skips the attempt)",
                 options.realtime_priority, refusal, options.realtime_priority);
  }
  clock_ = node_.CreatePublisher<rosgraph_msgs::msg::Clock>(dds::topics::kClock, dds::QosOf(dds::topics::kClock));
}

void ReplaySource::Run(const std::atomic<bool>& stop, Nanoseconds status_period_ns, std::atomic<Nanoseconds>& now_ns,
                       CommandIntake& intake) {
  node_.SetHealth(dds::Health::kOk, "");
  spdlog::warn("replay: drive commands are arbitrated and reported on {}, but a recording cannot be steered",
               dds::topics::kDriveStatus);
  Nanoseconds next_status = 0;
  dds::Counter& failed = node_.GetCounter("replay publish_failed");
  const bag::PlayStats stats = player_->Play(
      [&](const bag::BagMessage& message) {
        if (!publisher_->Publish(message)) failed.fetch_add(1);
        relayed_.fetch_add(1);
      },
      [&] { return stop.load(); },
      [&](std::int64_t bag_time_ns) {
        now_ns = bag_time_ns;
        clock_->Publish(ToClockMsg(bag_time_ns));
        if (bag_time_ns >= next_status) {
          intake.PublishStatus(bag_time_ns, intake.Arbitrate(bag_time_ns));
          next_status = bag_time_ns + status_period_ns;
        }
      });
  spdlog::info("replay: {} messages played{}", stats.messages, stop ? " (stopped)" : ", end of the bag");
  while (!stop) std::this_thread::sleep_for(kStopPollPeriod);
}

}  // namespace svr::gateway
