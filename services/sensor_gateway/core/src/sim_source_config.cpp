#include "svr/gateway/sim_source_config.h"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "svr/scenario/scenario_runner.h"
#include "svr/world/perturbation.h"
#include "svr/world/world_loader.h"

namespace svr::gateway {
namespace {

constexpr double kDeg = M_PI / 180;
constexpr double kMaxRateHz = 10000;

std::string ResolveRelativeTo(const std::string& origin, const std::string& path) {
  if (path.empty() || std::filesystem::path(path).is_absolute()) return path;
  return (std::filesystem::path(origin).parent_path() / path).lexically_normal().string();
}

/// enabled / rate_hz of an optional stream section; other keys are read by the caller.
sim::StreamConfig ReadStream(const std::optional<ConfigNode>& node, sim::StreamConfig stream) {
  if (!node) return stream;
  stream.enabled = node->Get<bool>("enabled", stream.enabled);
  stream.rate_hz = node->GetInRange<double>("rate_hz", 1e-3, kMaxRateHz, stream.rate_hz);
  return stream;
}

}  // namespace

SimSourceConfig SimSourceConfig::FromConfig(const ConfigNode& root) {
  SimSourceConfig c;
  const std::string& origin = root.Origin();
  const bool has_scenario = root.Has("scenario");
  const bool has_world = root.Has("world");
  if (has_scenario == has_world) {
    throw root.Error(has_scenario ? "world" : "", "give either 'scenario' or 'world' (with an optional 'physical'), "
                                                  "exactly one of them");
  }
  if (has_scenario) {
    c.scenario_path = ResolveRelativeTo(origin, root.Get<std::string>("scenario"));
    if (root.Has("physical")) throw root.Error("physical", "not allowed with 'scenario': the scenario names its perturbation");
    if (root.Has("initial_pose")) throw root.Error("initial_pose", "not allowed with 'scenario': the scenario gives the start");
    const std::string agents = root.Get<std::string>("agents", "physical");
    if (agents == "physical") {
      c.agents = SimAgentSelection::kPhysical;
    } else if (agents == "all") {
      c.agents = SimAgentSelection::kAll;
    } else if (agents == "none") {
      c.agents = SimAgentSelection::kNone;
    } else {
      throw root.Error("agents", "must be 'physical', 'all' or 'none', got '" + agents + "'");
    }
  } else {
    if (root.Has("agents")) throw root.Error("agents", "only with 'scenario': a world file has no agents");
    c.world_path = ResolveRelativeTo(origin, root.Get<std::string>("world"));
    c.physical_path = ResolveRelativeTo(origin, root.Get<std::string>("physical", std::string()));
    if (const auto pose = root.OptionalChild("initial_pose")) {
      c.initial_pose.x = pose->GetInRange<double>("x", -1e4, 1e4, 0.0);
      c.initial_pose.y = pose->GetInRange<double>("y", -1e4, 1e4, 0.0);
      c.initial_pose.yaw = pose->GetInRange<double>("yaw_deg", -360.0, 360.0, 0.0) * kDeg;
    }
  }

  sim::PhysicalSimConfig& sim = c.sim;
  sim.start_ns = root.GetInRange<std::int64_t>("start_time_ns", 0, std::int64_t{1} << 62, sim.start_ns);
  c.pacer.real_time_factor = root.GetInRange<double>("real_time_factor", 0.0, 100.0, c.pacer.real_time_factor);
  c.pacer.max_lag_s = root.GetInRange<double>("max_lag_s", 1e-3, 60.0, c.pacer.max_lag_s);
  c.seed = root.Get<std::uint64_t>("seed", c.seed);
  c.start_at_rest = root.Get<bool>("start_at_rest", c.start_at_rest);
  const std::string noise = root.Get<std::string>("noise", "realistic");
  if (noise == "realistic") {
    c.noise = sim::NoisePreset::kRealistic;
  } else if (noise == "ideal") {
    c.noise = sim::NoisePreset::kIdeal;
  } else {
    throw root.Error("noise", "must be 'realistic' or 'ideal', got '" + noise + "'");
  }
  sim.physics_rate_hz = root.GetInRange<double>("physics_rate_hz", 10.0, kMaxRateHz, sim.physics_rate_hz);
  sim.base_height_m = root.GetInRange<double>("base_height_m", 0.0, 2.0, sim.base_height_m);
  sim.stop_on_contact = root.Get<bool>("stop_on_contact", sim.stop_on_contact);
  const int threads = root.GetInRange<int>("threads", 0, 256, 0);

  sim.imu = ReadStream(root.OptionalChild("imu"), sim.imu);
  sim.wheel_odometry = ReadStream(root.OptionalChild("wheel_odometry"), sim.wheel_odometry);
  sim.ground_truth = ReadStream(root.OptionalChild("ground_truth"), sim.ground_truth);
  sim.clock = ReadStream(root.OptionalChild("clock"), sim.clock);

  if (const auto lidar = root.OptionalChild("lidar")) {
    const std::string model = lidar->Get<std::string>("model", "spinning16");
    if (model == "planar2d") {
      const sim::LidarConfig mount = sim.lidar;
      sim.lidar = sim::LidarConfig::Planar2D();
      sim.lidar.X_base_lidar = mount.X_base_lidar;
      sim.lidar.rate_hz = mount.rate_hz;
    } else if (model != "spinning16") {
      throw lidar->Error("model", "must be 'spinning16' or 'planar2d', got '" + model + "'");
    }
    const sim::StreamConfig stream = ReadStream(lidar, {sim.lidar_enabled, sim.lidar.rate_hz});
    sim.lidar_enabled = stream.enabled;
    sim.lidar.rate_hz = stream.rate_hz;
  }
  sim.lidar.threads = threads;

  if (const auto camera = root.OptionalChild("camera")) {
    sim.camera = ReadStream(camera, sim.camera);
    const int width = camera->GetInRange<int>("width", 16, 4096, sim.camera_model.width);
    const int height = camera->GetInRange<int>("height", 16, 4096, sim.camera_model.height);
    // Keep DefaultCamera's 70 degree horizontal field of view at any size, square pixels.
    sim.camera_model.width = width;
    sim.camera_model.height = height;
    sim.camera_model.fx = sim.camera_model.fy = (width / 2.0) / std::tan(35 * kDeg);
    sim.camera_model.cx = (width - 1) / 2.0;
    sim.camera_model.cy = (height - 1) / 2.0;
  }
  sim.camera_model.threads = threads;

  sim::ApplyNoise(c.seed, c.noise, sim);
  root.RejectUnknownKeys();
  try {
    sim.Validate();
    c.pacer.Validate();
  } catch (const std::invalid_argument& error) {
    throw root.Error("", error.what());
  }
  return c;
}

SimSourceConfig SimSourceConfig::LoadFile(const std::string& path) { return FromConfig(ConfigNode::LoadFile(path)); }

SimWorldSetup LoadSimWorld(const SimSourceConfig& config, const vehicle::VehicleParams& params) {
  SimWorldSetup setup;
  std::string world_path = config.world_path;
  std::string physical_path = config.physical_path;
  if (!config.scenario_path.empty()) {
    std::tie(world_path, physical_path) = scenario::ScenarioWorldPaths(config.scenario_path);
  }
  setup.physical = physical_path.empty() ? world::LoadWorld(world_path)
                                         : world::LoadPhysicalWorld(world_path, physical_path);
  if (!config.scenario_path.empty()) {
    setup.scenario = scenario::LoadScenario(config.scenario_path, setup.physical);
    if (config.agents == SimAgentSelection::kAll) scenario::MakeAgentsPhysical(*setup.scenario);
    if (config.agents == SimAgentSelection::kNone) {
      for (scenario::AgentSpec& agent : setup.scenario->agents) agent.physical = false;
    }
    setup.initial_state = scenario::ScenarioRunner::InitialEgoState(*setup.scenario, setup.physical, params);
    if (config.start_at_rest) setup.initial_state.speed = 0;
  } else {
    setup.initial_state.x = config.initial_pose.x;
    setup.initial_state.y = config.initial_pose.y;
    setup.initial_state.yaw = config.initial_pose.yaw;
  }
  return setup;
}

}  // namespace svr::gateway
