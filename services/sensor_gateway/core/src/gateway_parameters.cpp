#include "svr/gateway/gateway_parameters.h"

#include "svr/gateway/gateway_config.h"

namespace svr::gateway {
namespace {

// enabled and rate_hz of one simulated stream section.
void AddStream(std::vector<ParameterDoc>& docs, const std::string& section, const std::string& stream) {
  docs.push_back({"sim." + section + ".enabled", "simulate and publish the " + stream});
  docs.push_back({"sim." + section + ".rate_hz", "rate of the " + stream + ", Hz"});
}

std::vector<ParameterDoc> MakeDocs() {
  std::vector<ParameterDoc> docs = {
      {"source", "where the robot's sensors come from: sim (the physical stand-in world), ros2 (a real robot's "
                 "driver topics) or replay (a bag)"},
      {"status_rate_hz", "rate of /svr/drive/status, and the ros2 source's command rate, Hz"},
      {"arbitration.command_timeout_s",
       "watchdog: with no valid command for this long the robot brakes to a stop, s"},
      {"arbitration.max_future_stamp_s", "largest accepted command stamp ahead of now (clock skew), s"},
      {"arbitration.mode",
       "drive mode at start: manual, auto_expert or auto_policy (a fresh human command always wins)"},
      {"sim.wait_for_command_s", "hold the sim's start until a driver sends a first valid command; 0 = start at once, s"},
      {"sim.scenario",
       "scenario whose physical world (world and perturbation) and ego start the sim runs, relative to this file; "
       "give it or sim.world"},
      {"sim.agents",
       "with sim.scenario: which of its agents the sim drives in the physical world, seen by its camera and lidar "
       "and stopping the robot on contact: physical (those marked physical: true), all, or none"},
      {"sim.world", "world file the sim runs instead of a scenario, relative to this file"},
      {"sim.physical", "with sim.world: its perturbation file (the physical world); \"\" = the world itself"},
      {"sim.initial_pose.x", "with sim.world: the robot's start in the physical world, x, m"},
      {"sim.initial_pose.y", "... y, m"},
      {"sim.initial_pose.yaw_deg", "... yaw, deg"},
      {"sim.start_time_ns", "simulated time at the start (to /clock readers 0 means no clock yet), ns"},
      {"sim.real_time_factor", "simulated seconds per wall second; 0 = as fast as possible"},
      {"sim.max_lag_s", "lag behind wall time beyond which an overrun is counted and the pacing re-anchored, s"},
      {"sim.seed", "one seed for every sensor's noise"},
      {"sim.start_at_rest", "start standing instead of at the scenario's ego speed (colocation initialises at rest)"},
      {"sim.noise", "sensor noise: realistic or ideal (none)"},
      {"sim.physics_rate_hz", "fixed physics step rate, Hz"},
      {"sim.base_height_m", "height of the base frame above the ground, m"},
      {"sim.stop_on_contact", "a contact with a wall, box, post or physical agent stops the robot (speed 0, motion into "
                              "it blocked); false: contacts are only reported"},
      {"sim.threads", "ray-casting threads of the lidar and camera; 0 = all cores"},
  };
  AddStream(docs, "imu", "IMU");
  AddStream(docs, "wheel_odometry", "wheel odometry");
  AddStream(docs, "ground_truth", "ground-truth pose");
  AddStream(docs, "clock", "/clock");
  docs.insert(docs.end(), {
      {"sim.lidar.model", "spinning16 (the robot's 16-beam lidar) or planar2d"},
      {"sim.lidar.enabled", "simulate and publish the lidar"},
      {"sim.lidar.rate_hz", "lidar scan rate, Hz"},
      {"sim.camera.enabled", "simulate and publish the camera"},
      {"sim.camera.rate_hz", "camera frame rate, Hz"},
      {"sim.camera.width", "image width (70 deg horizontal field of view at any size), px"},
      {"sim.camera.height", "image height, px"},
      {"replay.bag", "bag recorded from a robot (svr_recorder, or ros2 bag record of its drivers), relative to this "
                     "file; robot topic names are mapped as under ros2"},
      {"replay.rate", "replay speed factor (2 = twice as fast)"},
      {"replay.start_offset_s", "seconds of the bag's beginning skipped, s"},
      {"replay.loop", "start over at the end"},
      {"replay.ground_truth", "also replay the /svr/sim/... topics of a bag recorded in the sim"},
      {"replay.realtime_priority", "SCHED_FIFO priority of the player's threads where permitted; 0 = normal scheduler"},
      {"ros2.scan", "a sensor_msgs/LaserScan topic converted to the lidar cloud; \"\" = none"},
      {"ros2.command_output", "twist (geometry_msgs/Twist on cmd_vel) or ackermann (AckermannDriveStamped)"},
      {"ros2.lidar_points", "robot driver's PointCloud2 topic"},
      {"ros2.imu", "robot driver's Imu topic"},
      {"ros2.camera_image", "robot driver's Image topic"},
      {"ros2.camera_info", "robot driver's CameraInfo topic"},
      {"ros2.odom", "robot driver's Odometry topic (wheel odometry)"},
      {"ros2.cmd_vel", "robot driver's command topic"},
      {"ros2.svr_lidar_points", "SVR topic the lidar cloud is relayed to"},
      {"ros2.svr_imu", "SVR topic the IMU is relayed to"},
      {"ros2.svr_camera_image", "SVR topic the image is relayed to"},
      {"ros2.svr_camera_info", "SVR topic the camera info is relayed to"},
      {"ros2.svr_odom", "SVR topic the wheel odometry is relayed to"},
  });
  return docs;
}

}  // namespace

const std::vector<ParameterDoc>& GatewayParameterDocs() {
  static const std::vector<ParameterDoc> docs = MakeDocs();
  return docs;
}

ParameterTableSpec GatewayParameterTable() {
  return {"sensor_gateway",
          {{"deploy/config/sensor_gateway.yaml", ""},
           {"deploy/config/sensor_gateway.world.yaml", "with the sim on a world file instead of a scenario"}},
          [](const ConfigNode& root) { GatewayConfig::FromConfig(root); },
          GatewayParameterDocs()};
}

}  // namespace svr::gateway
