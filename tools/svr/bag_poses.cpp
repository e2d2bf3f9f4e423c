#include "bag_poses.h"

#include <algorithm>
#include <stdexcept>

#include "svr/msgs/geometry.h"
#include "svr/msgs/time.h"

namespace svr::cli {

std::map<std::string, std::uint64_t> ReadTopics(const std::string& bag,
                                                const std::map<std::string, std::string>& types,
                                                const std::function<bool(const bag::BagMessage&)>& decode) {
  bag::BagReader reader(bag);
  std::vector<std::string> wanted;
  for (const auto& [topic, count] : reader.Info().topics) {
    (void)count;
    const auto type = types.find(topic.name);
    if (type != types.end() && topic.type != type->second) {
      throw std::runtime_error("the bag has " + topic.name + " as " + topic.type + ", expected " + type->second);
    }
  }
  for (const auto& [topic, type] : types) wanted.push_back(topic);
  reader.SetTopicFilter(wanted);
  std::map<std::string, std::uint64_t> failures;
  while (const std::optional<bag::BagMessage> message = reader.ReadNext()) {
    bool decoded = false;
    try {
      decoded = decode(*message);
    } catch (const std::exception&) {
      decoded = false;
    }
    if (!decoded) ++failures[message->topic];
  }
  return failures;
}

void AppendPose(std::vector<StampedPose>& poses, const nav_msgs::msg::Odometry& odom) {
  const std::int64_t t_ns = msgs::ToNanoseconds(odom.header().stamp());
  if (!poses.empty() && t_ns <= poses.back().t_ns) return;
  poses.push_back({t_ns, msgs::ToEigen(odom.pose().pose())});
}

std::optional<Eigen::Isometry3d> InterpolatePose(const std::vector<StampedPose>& poses, std::int64_t t_ns,
                                                 std::int64_t max_gap_ns) {
  const auto after = std::lower_bound(poses.begin(), poses.end(), t_ns,
                                      [](const StampedPose& pose, std::int64_t t) { return pose.t_ns < t; });
  if (after == poses.end()) return std::nullopt;
  if (after->t_ns == t_ns) return after->X;
  if (after == poses.begin()) return std::nullopt;
  const StampedPose& before = *std::prev(after);
  if (t_ns - before.t_ns > max_gap_ns || after->t_ns - t_ns > max_gap_ns) return std::nullopt;
  const double s = static_cast<double>(t_ns - before.t_ns) / static_cast<double>(after->t_ns - before.t_ns);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = (1 - s) * before.X.translation() + s * after->X.translation();
  X.linear() = Eigen::Quaterniond(before.X.linear()).slerp(s, Eigen::Quaterniond(after->X.linear())).toRotationMatrix();
  return X;
}

}  // namespace svr::cli
