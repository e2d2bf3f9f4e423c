#include "svr/eval/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "svr/geometry/so3.h"
#include "svr/world/perturbation.h"
#include "svr/world/world_loader.h"

namespace svr::eval {

namespace {

void Require(bool ok, const std::string& field, const std::string& rule, double value) {
  if (ok) return;
  std::ostringstream os;
  os << "LoopConfig." << field << " must be " << rule << " (got " << value << ")";
  throw std::invalid_argument(os.str());
}

// The physical world of the scenario: its perturbation applied to the twin (or only the
// perturbation's calibration offset, when not as built); the twin itself if it names none.
world::World PhysicalWorldOf(const world::World& twin, const std::string& perturbation_path, bool as_built,
                             const std::function<void(world::Perturbation&)>& edit) {
  if (perturbation_path.empty() && !edit) return twin;
  world::Perturbation perturbation;
  if (!perturbation_path.empty()) perturbation = world::LoadPerturbation(perturbation_path);
  if (!as_built) {
    world::Perturbation offset_only;
    offset_only.world_name = perturbation.world_name;
    offset_only.X_physical_virtual = perturbation.X_physical_virtual;
    perturbation = offset_only;
  }
  if (edit) edit(perturbation);
  return world::ApplyPerturbation(twin, perturbation);
}

}  // namespace

void LoopConfig::Validate() const {
  if (scenario_path.empty()) throw std::invalid_argument("LoopConfig.scenario_path is empty");
  sim.Validate();
  Require(std::isfinite(control_rate_hz) && control_rate_hz >= 1 && control_rate_hz <= sim.physics_rate_hz,
          "control_rate_hz", "in [1, sim.physics_rate_hz = " + std::to_string(sim.physics_rate_hz) + "] Hz",
          control_rate_hz);
  Require(std::isfinite(rest_s) && rest_s >= 0, "rest_s", "finite and >= 0", rest_s);
  Require(std::isfinite(duration_s) && duration_s >= 0, "duration_s", "finite and >= 0", duration_s);
  Require(std::isfinite(announce_distance_m) && announce_distance_m >= 0, "announce_distance_m", "finite and >= 0 m",
          announce_distance_m);
  Require(sim.ground_truth.enabled, "sim.ground_truth.enabled", "true (the loop drives from the truth)", 0);
  policy_delay.Validate();
  if (steering_noise) steering_noise->Validate();
  if (stop_and_go) stop_and_go->Validate();
}

LoopConfig LoopConfig::CameraDrive(const std::string& scenario_path, double camera_rate_hz, double rest_s,
                                   double duration_s) {
  LoopConfig config;
  config.scenario_path = scenario_path;
  config.sim = TruthOnly();
  config.sim.camera.enabled = true;
  config.sim.camera.rate_hz = camera_rate_hz;
  config.rest_s = rest_s;
  config.duration_s = duration_s;
  config.start_at_rest = true;
  return config;
}

sim::PhysicalSimConfig LoopConfig::TruthOnly() {
  sim::PhysicalSimConfig config;
  config.imu.enabled = false;
  config.lidar_enabled = false;
  config.camera.enabled = false;
  config.wheel_odometry.enabled = false;
  config.clock.enabled = false;
  return config;
}

// Keeps the latest ground truth for the loop, then passes every sample on to the caller's sink.
class ClosedLoop::TruthTap : public sim::SimSink {
 public:
  TruthTap(std::optional<sim::GroundTruthEvent>& truth, sim::SimSink* next) : truth_(truth), next_(next) {}
  void OnImu(const sim::ImuEvent& event) override {
    if (next_) next_->OnImu(event);
  }
  void OnLidar(const sim::LidarEvent& event) override {
    if (next_) next_->OnLidar(event);
  }
  void OnCamera(const sim::CameraEvent& event) override {
    if (next_) next_->OnCamera(event);
  }
  void OnWheelOdometry(const sim::WheelOdometryEvent& event) override {
    if (next_) next_->OnWheelOdometry(event);
  }
  void OnGroundTruth(const sim::GroundTruthEvent& event) override {
    truth_ = event;
    if (next_) next_->OnGroundTruth(event);
  }
  void OnClock(Nanoseconds now_ns) override {
    if (next_) next_->OnClock(now_ns);
  }

 private:
  std::optional<sim::GroundTruthEvent>& truth_;
  sim::SimSink* next_;
};

ClosedLoop::ClosedLoop(const LoopConfig& config, std::unique_ptr<policy::Policy> policy)
    : config_((config.Validate(), config)) {
  const auto [world_path, perturbation_path] = scenario::ScenarioWorldPaths(config_.scenario_path);
  twin_ = world::LoadWorld(world_path);
  physical_ = PhysicalWorldOf(twin_, perturbation_path, config_.as_built, config_.edit_physical);
  scenario_ = scenario::LoadScenario(config_.scenario_path, twin_);
  if (config_.agents_physical) scenario::MakeAgentsPhysical(scenario_);
  scenario::Scenario physical_scenario = scenario::LoadScenario(config_.scenario_path, physical_);
  if (config_.edit_scenario) {
    config_.edit_scenario(scenario_);
    config_.edit_scenario(physical_scenario);
  }

  // The robot starts at the start of its lane as built; the twin's start is where a
  // colocation method believes it is (their difference is the calibration error).
  vehicle::VehicleState start = scenario::ScenarioRunner::InitialEgoState(physical_scenario, physical_, params_);
  if (config_.start_at_rest) start.speed = 0;
  twin_start_ = scenario::ScenarioRunner::InitialEgoState(scenario_, twin_, params_);

  route_ = std::make_unique<scenario::Route>(twin_, scenario_.ego.route, scenario_.ego.start);
  runner_ = std::make_unique<scenario::ScenarioRunner>(scenario_, twin_, params_);
  monitor_ = std::make_unique<scenario::EpisodeMonitor>(twin_, *route_, params_);
  route_progress_ = std::make_unique<policy::RouteProgress>(*route_, config_.announce_distance_m);
  if (policy) {
    policy_ = std::move(policy);
  } else {
    policy::PolicyContext context;
    context.route = route_.get();
    context.params = params_;
    context.target_speed_mps = scenario_.ego.target_speed_mps;
    policy_ = policy::MakePolicy(config_.driver, context);
  }
  if (config_.policy_delay.observation_delay_s > 0 || config_.policy_delay.decide_every > 1) {
    policy_ = std::make_unique<DelayedPolicy>(std::move(policy_), config_.policy_delay);
  }
  if (config_.steering_noise) {
    auto noisy = std::make_unique<NoisySteeringPolicy>(std::move(policy_), *config_.steering_noise);
    noisy_ = noisy.get();
    policy_ = std::move(noisy);
  }
  if (config_.stop_and_go) {
    auto stops = std::make_unique<StopAndGoPolicy>(std::move(policy_), *config_.stop_and_go);
    stop_and_go_ = stops.get();
    policy_ = std::move(stops);
  }
  sim_ = std::make_unique<sim::PhysicalSim>(physical_, params_, start, config_.sim);
  const world::InstanceId first_physical = scenario::FirstAgentInstance(physical_);
  for (std::size_t i = 0; i < scenario_.agents.size(); ++i) {
    const scenario::AgentSpec& agent = scenario_.agents[i];
    if (!agent.physical) continue;
    sim_->AddAgent(agent.id, scenario::AppearanceOf(agent, physical_), static_cast<world::InstanceId>(first_physical + i));
    physical_agents_.push_back(i);
  }
  PlacePhysicalAgents();
  period_ns_ = static_cast<std::int64_t>(std::llround(1e9 / config_.control_rate_hz));
  end_s_ = config_.rest_s + (config_.duration_s > 0 ? config_.duration_s : scenario_.duration_s);
}

ClosedLoop::~ClosedLoop() = default;

double ClosedLoop::time_s() const { return static_cast<double>(sim_->now() - config_.sim.start_ns) * 1e-9; }

bool ClosedLoop::finished() const {
  return sim_->now() >= config_.sim.start_ns + static_cast<std::int64_t>(end_s_ * 1e9);
}

bool ClosedLoop::resting() const { return !truth_ || time_s() < config_.rest_s; }

vehicle::VehicleState ClosedLoop::ego_in_twin() const {
  if (!truth_) throw std::logic_error("ClosedLoop::ego_in_twin: no ground truth yet");
  vehicle::VehicleState ego = truth_->state;
  const Eigen::Isometry3d& X = truth_->X_virtual_base;
  ego.x = X.translation().x();
  ego.y = X.translation().y();
  ego.yaw = geometry::YawOf(X.linear());
  return ego;
}

void ClosedLoop::PlaceEgoOnRoute(double s_m) {
  if (!std::isfinite(s_m)) throw std::invalid_argument("ClosedLoop::PlaceEgoOnRoute: non-finite s");
  const double length = route_->Length();
  if (route_->closed()) s_m = std::fmod(std::fmod(s_m, length) + length, length);  // s may be unwrapped
  s_m = std::clamp(s_m, 0.0, length);
  const Eigen::Vector2d p = route_->path().PointAt(s_m);
  const world::Pose2 X_virtual_base{p.x(), p.y(), route_->path().HeadingAt(s_m)};
  const Eigen::Isometry3d X_physical_base = sim_->X_physical_virtual() * X_virtual_base.ToIsometry();
  const Eigen::Vector3d x_axis = X_physical_base.linear().col(0);
  sim_->PlaceVehicle(X_physical_base.translation().x(), X_physical_base.translation().y(),
                     std::atan2(x_axis.y(), x_axis.x()));
  monitor_->RelocateEgo(s_m);
  route_progress_->Relocate(s_m);
}

void ClosedLoop::SetCameraImage(cv::Mat rgb, Nanoseconds stamp_ns) {
  camera_ = policy::CameraImage{std::move(rgb), stamp_ns};
}

bool ClosedLoop::Step(sim::SimSink* sink) {
  if (finished()) return false;
  TruthTap tap(truth_, sink);
  sim_->AdvanceBy(period_ns_, tap);  // (1)
  if (resting()) {                   // (2)
    sim_->SetCommand(vehicle::ActuatorCommand{0, 0, 1});
    return true;
  }
  const vehicle::VehicleState ego = ego_in_twin();
  runner_->Step(static_cast<double>(period_ns_) * 1e-9, ego);  // (3)
  PlacePhysicalAgents();
  monitor_->Update(runner_->time_s(), ego, *runner_);            // (4)
  ReportPhysicalContacts();
  policy::PolicyInput input = policy::PrivilegedInput(*runner_, twin_, ego);  // (5)
  route_progress_->Update(Eigen::Vector2d(ego.x, ego.y));
  input.command = route_progress_->command();
  input.now_ns = sim_->now();
  input.camera = camera_;
  if (!policy_->privileged()) {
    input.obstacles.clear();
    input.lights.clear();
  }
  if (!config_.driver_sees_lights) input.lights.clear();
  decision_ = policy_->Decide(input);
  // The driver's own decision, beneath every perturbation.
  if (noisy_ != nullptr) {
    label_ = noisy_->label();
  } else {
    label_ = stop_and_go_ != nullptr ? stop_and_go_->label() : decision_;
  }
  sim_->SetCommand(decision_.actuators);
  return true;
}

void ClosedLoop::PlacePhysicalAgents() {
  if (physical_agents_.empty()) return;
  const Eigen::Isometry3d& X_physical_virtual = sim_->X_physical_virtual();
  std::vector<world::Pose2> X_physical_agent;
  for (const std::size_t i : physical_agents_) {
    const Eigen::Isometry3d X = X_physical_virtual * runner_->agents()[i].pose.ToIsometry();
    X_physical_agent.push_back({X.translation().x(), X.translation().y(), geometry::YawOf(X.linear())});
  }
  sim_->SetAgentPoses(X_physical_agent);
}

void ClosedLoop::ReportPhysicalContacts() {
  const std::vector<sim::ContactEvent>& contacts = sim_->contacts();
  if (contacts.size() == physical_contacts_.size()) return;
  const double runner_minus_loop_s = runner_->time_s() - time_s();  // the rest, and the first period
  for (std::size_t k = physical_contacts_.size(); k < contacts.size(); ++k) {
    physical_contacts_.push_back({contacts[k].time_s + runner_minus_loop_s, contacts[k].other, contacts[k].ego_speed_mps});
  }
  monitor_->UpdatePhysicalContacts(physical_contacts_);
}

}  // namespace svr::eval
