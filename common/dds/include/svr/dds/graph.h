#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace svr::dds {

/// One remote DDS writer or reader, as announced in discovery.
struct DiscoveredEndpoint {
  std::string guid;            ///< printable GUID
  std::string participant;     ///< printable GUID prefix of its participant
  std::string dds_topic;       ///< "rt/svr/real/imu"
  std::string dds_type;        ///< "sensor_msgs::msg::dds_::Imu_"
  bool is_writer = false;
  bool reliable = false;
  bool transient_local = false;
  bool has_type_information = false;  ///< the endpoint announced XTypes type information
  bool has_type_object = false;       ///< the endpoint announced a (v1) type object
};

struct DiscoveredParticipant {
  std::string guid_prefix;
  std::string name;  ///< participant name: the SVR node name, or a ROS 2 context name
};

/// What one participant has learnt about the domain, at one instant.
struct GraphSnapshot {
  std::vector<DiscoveredParticipant> participants;
  std::vector<DiscoveredEndpoint> endpoints;

  /// Participant name for a GUID prefix, or the prefix itself if unknown.
  std::string ParticipantName(const std::string& guid_prefix) const;
};

}  // namespace svr::dds
