#include "svr/gateway/replay_routes.h"

#include <map>

namespace svr::gateway {
namespace {

bool StartsWith(const std::string& text, const char* prefix) { return text.rfind(prefix, 0) == 0; }

}  // namespace

ReplayRouting RouteReplayTopics(const bag::BagInfo& bag, const Ros2TopicMap& robot_topics, bool ground_truth) {
  std::map<std::string, std::string> renames;  // robot driver name -> SVR name
  for (const TopicRoute& route : robot_topics.SensorRoutes()) renames[route.from] = route.to;
  ReplayRouting routing;
  for (const auto& [topic, count] : bag.topics) {
    std::string svr_topic;
    if (const auto rename = renames.find(topic.name); rename != renames.end()) {
      svr_topic = rename->second;
    } else if (StartsWith(topic.name, kRealTopicPrefix) || (ground_truth && StartsWith(topic.name, kSimTopicPrefix))) {
      svr_topic = topic.name;
    } else {
      routing.skipped.push_back(topic.name);
      continue;
    }
    routing.routes.push_back({topic.name, svr_topic, topic.type, count});
  }
  return routing;
}

bag::PlayOptions ReplayPlayOptions(const ReplaySourceConfig& config, const ReplayRouting& routing) {
  bag::PlayOptions options;
  options.rate = config.rate;
  options.start_offset_s = config.start_offset_s;
  options.loop = config.loop;
  options.own_thread_min_bytes = bag::PlayOptions::kLargeMessageBytes;
  options.realtime_priority = config.realtime_priority;
  for (const ReplayRoute& route : routing.routes) options.topics.push_back(route.bag_topic);
  return options;
}

}  // namespace svr::gateway
