// `svr topic ...` and `svr node list`: the DDS-graph inspection commands.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

namespace svr {
class ShutdownSignal;
}

namespace svr::cli {

struct GraphOptions {
  std::chrono::milliseconds discovery_wait{2000};  ///< how long to listen before answering
  bool show_dds_names = false;                     ///< print DDS topic/type names as well
};

struct StreamOptions {
  std::string topic;                                ///< ROS 2 name, e.g. /svr/real/imu
  std::chrono::milliseconds discovery_timeout{5000};  ///< give up if no writer appears
  std::optional<double> duration_s;                 ///< stop after this long (default: until Ctrl-C)
  std::optional<std::uint64_t> count;               ///< stop after this many samples
  bool reliable = false;                            ///< subscribe reliable (default best effort)
  bool transient_local = false;                     ///< also get a latched sample (static topics)
  std::size_t window = 10000;                       ///< hz: samples in the statistics window
  std::size_t max_elements = 32;                    ///< echo: longer arrays are summarised
};

int TopicList(const GraphOptions& options);
int NodeList(const GraphOptions& options);
int TopicEcho(const StreamOptions& options, ShutdownSignal& shutdown);
int TopicHz(const StreamOptions& options, ShutdownSignal& shutdown);
int TopicBw(const StreamOptions& options, ShutdownSignal& shutdown);

}  // namespace svr::cli
