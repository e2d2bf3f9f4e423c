#pragma once

namespace svr::dds {

/// Largest domain id whose RTPS port mapping fits in 16 bits with the default port parameters.
inline constexpr int kMaxDomainId = 232;

/// The DDS domain of this process: SVR_DOMAIN_ID, else ROS_DOMAIN_ID (so ROS 2 tools set up
/// for the robot see the same domain), else 0.
/// @throws std::invalid_argument naming the variable if its value is not an integer in
///         [0, kMaxDomainId].
int DomainIdFromEnvironment();

}  // namespace svr::dds
