// svr_demo_sensors: a synthetic IMU and spinning lidar on DDS, for trying the runtime and the
// `svr topic` tools before the sensor gateway exists. Not a simulator: the motion is a
// constant yaw rate inside a cylindrical room.
#include <CLI/CLI.hpp>
#include <cmath>
#include <optional>
#include <spdlog/spdlog.h>
#include <thread>

#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/base/cli.h"
#include "svr/base/config.h"
#include "svr/base/logging.h"
#include "svr/base/shutdown.h"
#include "svr/dds/node.h"
#include "svr/dds/topics.h"
#include "svr/msgs/pointcloud2.h"
#include "svr/msgs/time.h"

namespace {

constexpr double kGravity = 9.80665;  // m/s^2, standard gravity

struct DemoConfig {
  double imu_rate_hz = 200.0;
  std::string imu_frame = "imu_link";
  std::string imu_topic = svr::dds::topics::kDemoImu;
  double yaw_rate_rad_s = 0.3;
  double lidar_rate_hz = 10.0;
  int lidar_beams = 16;
  int lidar_points_per_beam = 1800;
  double room_radius_m = 5.0;
  std::string lidar_frame = "lidar_link";
  std::string lidar_topic = svr::dds::topics::kDemoLidar;

  static DemoConfig FromYaml(const svr::ConfigNode& root) {
    DemoConfig c;
    const svr::ConfigNode imu = root.Child("imu");
    c.imu_rate_hz = imu.GetInRange<double>("rate_hz", 1.0, 2000.0, c.imu_rate_hz);
    c.imu_frame = imu.Get<std::string>("frame_id", c.imu_frame);
    c.imu_topic = imu.Get<std::string>("topic", c.imu_topic);
    c.yaw_rate_rad_s = imu.GetInRange<double>("yaw_rate_rad_s", -10.0, 10.0, c.yaw_rate_rad_s);
    const svr::ConfigNode lidar = root.Child("lidar");
    c.lidar_rate_hz = lidar.GetInRange<double>("rate_hz", 0.1, 100.0, c.lidar_rate_hz);
    c.lidar_beams = lidar.GetInRange<int>("beams", 1, 128, c.lidar_beams);
    c.lidar_points_per_beam = lidar.GetInRange<int>("points_per_beam", 1, 10000, c.lidar_points_per_beam);
    c.room_radius_m = lidar.GetInRange<double>("room_radius_m", 0.5, 200.0, c.room_radius_m);
    c.lidar_frame = lidar.Get<std::string>("frame_id", c.lidar_frame);
    c.lidar_topic = lidar.Get<std::string>("topic", c.lidar_topic);
    root.RejectUnknownKeys();
    return c;
  }
};

sensor_msgs::msg::Imu MakeImu(const DemoConfig& config, std::int64_t stamp_ns, double t) {
  sensor_msgs::msg::Imu imu;
  imu.header().stamp(svr::msgs::ToTimeMsg(stamp_ns));
  imu.header().frame_id(config.imu_frame);
  const double yaw = config.yaw_rate_rad_s * t;
  imu.orientation().z(std::sin(yaw / 2));
  imu.orientation().w(std::cos(yaw / 2));
  imu.angular_velocity().z(config.yaw_rate_rad_s);
  imu.linear_acceleration().x(0.2 * std::sin(2 * M_PI * 0.5 * t));
  imu.linear_acceleration().z(kGravity);
  for (int i : {0, 4, 8}) {
    imu.orientation_covariance()[i] = 1e-4;
    imu.angular_velocity_covariance()[i] = 1e-6;
    imu.linear_acceleration_covariance()[i] = 1e-4;
  }
  return imu;
}

sensor_msgs::msg::PointCloud2 MakeScan(const DemoConfig& config, std::int64_t stamp_ns, double t) {
  std::vector<svr::msgs::LidarPoint> points;
  points.reserve(static_cast<std::size_t>(config.lidar_beams * config.lidar_points_per_beam));
  const double sweep_s = 1.0 / config.lidar_rate_hz;
  const double yaw0 = config.yaw_rate_rad_s * t;
  for (int column = 0; column < config.lidar_points_per_beam; ++column) {
    const double azimuth = 2 * M_PI * column / config.lidar_points_per_beam;
    const double time_offset = sweep_s * column / config.lidar_points_per_beam;
    // The room is fixed; the sensor turns with the vehicle, so azimuths shift in the scan.
    const double world_azimuth = azimuth + yaw0;
    for (int beam = 0; beam < config.lidar_beams; ++beam) {
      const double elevation = config.lidar_beams == 1 ? 0.0 : (-15.0 + 30.0 * beam / (config.lidar_beams - 1)) * M_PI / 180;
      const double wall_bump = 0.05 * std::sin(6 * world_azimuth);  // breaks the symmetry
      const double range = (config.room_radius_m + wall_bump) / std::cos(elevation);
      svr::msgs::LidarPoint p;
      p.position = Eigen::Vector3f(static_cast<float>(range * std::cos(elevation) * std::cos(azimuth)),
                                   static_cast<float>(range * std::cos(elevation) * std::sin(azimuth)),
                                   static_cast<float>(range * std::sin(elevation)));
      p.intensity = static_cast<float>(50 + 50 * std::cos(3 * world_azimuth));
      p.ring = static_cast<std::uint16_t>(beam);
      p.time_offset_s = static_cast<float>(time_offset);
      points.push_back(p);
    }
  }
  std_msgs::msg::Header header;
  header.stamp(svr::msgs::ToTimeMsg(stamp_ns));
  header.frame_id(config.lidar_frame);
  return svr::msgs::ToPointCloud2(points, header);
}

}  // namespace

int main(int argc, char** argv) {
  svr::ShutdownSignal shutdown;
  CLI::App app{"svr_demo_sensors: synthetic IMU and lidar streams on DDS"};
  svr::CommonOptions common;
  svr::AddCommonOptions(app, common);
  std::optional<double> duration_s;
  app.add_option("--duration", duration_s, "stop after this many seconds (default: until SIGINT/SIGTERM)");
  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;

  try {
    svr::InitLogging("svr_demo_sensors", common.log_level);
    const DemoConfig config =
        common.config_path.empty() ? DemoConfig{} : DemoConfig::FromYaml(svr::ConfigNode::LoadFile(common.config_path));

    svr::dds::NodeOptions node_options;
    node_options.name = "svr_demo_sensors";
    svr::dds::Node node(node_options);
    auto imu_writer = node.CreatePublisher<sensor_msgs::msg::Imu>(config.imu_topic, svr::dds::TopicQos::Sensor());
    auto lidar_writer = node.CreatePublisher<sensor_msgs::msg::PointCloud2>(config.lidar_topic, svr::dds::TopicQos::Sensor());
    node.SetHealth(svr::dds::Health::kOk);
    spdlog::info("publishing {} at {} Hz and {} at {} Hz ({} points) on domain {}", config.imu_topic,
                 config.imu_rate_hz, config.lidar_topic, config.lidar_rate_hz,
                 config.lidar_beams * config.lidar_points_per_beam, node.domain_id());

    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    const auto imu_period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / config.imu_rate_hz));
    const auto lidar_period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / config.lidar_rate_hz));
    auto next_imu = start;
    auto next_lidar = start;
    while (!shutdown.Requested()) {
      const auto now = Clock::now();
      if (duration_s && now - start >= std::chrono::duration<double>(*duration_s)) break;
      const double t = std::chrono::duration<double>(now - start).count();
      if (now >= next_imu) {
        imu_writer->Publish(MakeImu(config, node.Now(), t));
        next_imu += imu_period;
      }
      if (now >= next_lidar) {
        lidar_writer->Publish(MakeScan(config, node.Now(), t));
        next_lidar += lidar_period;
      }
      std::this_thread::sleep_until(std::min(next_imu, next_lidar));
    }
    node.SetHealth(svr::dds::Health::kStopping);
    spdlog::info("stopped after {:.1f} s", std::chrono::duration<double>(Clock::now() - start).count());
  } catch (const svr::ConfigError& error) {
    spdlog::error("{}", error.what());
    return 2;
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 1;
  }
  return 0;
}
