#include "bag_poses.h"

#include <algorithm>
#include <stdexcept>

#include "svr/msgs/geometry.h"
#include "svr/msgs/time.h"

namespace svr::cli {

void CheckTopicTypes(const recorder::BagInfo& info, const std::map<std::string, std::string>& expected) {
  for (const auto& [topic, count] : info.topics) {
    (void)count;
    const auto type = expected.find(topic.name);
    if (type != expected.end() && topic.type != type->second) {
      throw std::runtime_error("the bag has " + topic.name + " as " + topic.type + ", expected " + type->second);
    }
  }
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
