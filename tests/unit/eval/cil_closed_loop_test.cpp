// The loop harness gives a non-privileged driver what it needs: the camera images a
// CameraPipeline delivers (ClosedLoop::SetCameraImage) and the route planner's command
// (PolicyInput::command, from policy::RouteProgress as the policy node's), without the
// privileged obstacles and lights. A CilPolicy on a seeded small random network (saved here)
// drives a few seconds of the shipped turns scenario; the route command changes to the right
// turn before x_west when the driver follows the route.

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "svr/cil/model_io.h"
#include "svr/cil/network.h"
#include "svr/eval/camera_pipeline.h"
#include "svr/eval/closed_loop.h"
#include "svr/policy/cil_policy.h"
#include "svr/policy/expert_driver.h"

namespace svr::eval {
namespace {

constexpr std::int64_t kStartNs = 1'000'000'000;

const std::string& ModelPath() {
  static const std::string path = [] {
    const std::string dir = ::testing::TempDir() + "/cil_closed_loop_test_" + std::to_string(::getpid());
    std::filesystem::create_directories(dir);
    torch::set_num_threads(1);
    torch::manual_seed(5);
    cil::NetworkConfig config;
    config.width_multiplier = 0.0625;
    cil::CilNetwork network(config);
    const std::string p = dir + "/policy.pt";
    cil::SaveModel(network, p);
    return p;
  }();
  return path;
}

// The turns scenario with ground truth and the 15 Hz 320 x 240 camera, from rest.
LoopConfig TurnsWithCamera(double duration_s) {
  LoopConfig config;
  config.scenario_path = std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/turns.yaml";
  config.sim = LoopConfig::TruthOnly();
  config.sim.start_ns = kStartNs;
  config.sim.camera.enabled = true;
  config.duration_s = duration_s;
  return config;
}

std::unique_ptr<policy::CilPolicy> MakeCil() {
  policy::CilPolicyConfig config;
  config.model_path = ModelPath();
  config.target_speed_mps = 0.5;  // turns.yaml's
  return std::make_unique<policy::CilPolicy>(config);
}

// Wires the pipeline's real frames to the loop's driver, as a benchmark does.
CameraPipeline::FrameCallback FeedTo(ClosedLoop& loop, int& frames) {
  return [&loop, &frames](const CameraSample& sample) {
    loop.SetCameraImage(sample.real.rgb, sample.stamp_ns);
    ++frames;
  };
}

TEST(ClosedLoopCil, ACilPolicyDrivesOnTheCameraPipelinesImages) {
  auto cil = MakeCil();
  policy::CilPolicy* driver = cil.get();
  ClosedLoop loop(TurnsWithCamera(3.0), std::move(cil));
  int frames = 0;
  CameraPipeline pipeline(loop, CameraPipelineConfig{}, FeedTo(loop, frames));
  int steps = 0;
  while (loop.Step(&pipeline)) ++steps;
  const policy::CilPolicyStats stats = driver->stats();
  EXPECT_GE(frames, 40);  // 15 Hz x 3 s
  // 20 Hz x 3 s decisions: at most the first ones before the first frame brake, none stale
  // (frames come every 67 ms, the max age is 250 ms), none rejected.
  EXPECT_EQ(stats.decisions + stats.braked_no_image, static_cast<std::uint64_t>(steps));
  EXPECT_LE(stats.braked_no_image, 2U);
  EXPECT_EQ(stats.braked_stale_image, 0U);
  EXPECT_EQ(stats.rejected_images(), 0U);
  EXPECT_EQ(loop.decision().reason.rfind("cil ", 0), 0U) << loop.decision().reason;
  EXPECT_TRUE(std::isfinite(loop.decision().actuators.steer));
}

// A non-privileged driver that records what the harness gives it and lets the CIL network
// decide on it, but drives as the expert on the same (unprivileged) input, so that the ego
// follows the route to its first junction; turns.yaml has no other traffic, and its light at
// x_west is green until after the ego has crossed.
class RecordingDriver : public policy::Policy {
 public:
  RecordingDriver(const scenario::Route& route, std::unique_ptr<policy::CilPolicy> cil)
      : expert_(route, vehicle::VehicleParams{}, Expert()), cil_(std::move(cil)) {}
  policy::DriveDecision Decide(const policy::PolicyInput& input) override {
    commands.push_back(input.command);
    saw_privileged_state = saw_privileged_state || !input.obstacles.empty() || !input.lights.empty();
    cil_decisions.push_back(cil_->Decide(input));
    return expert_.Decide(input);
  }
  std::string name() const override { return "recording"; }
  bool privileged() const override { return false; }

  std::vector<policy::HighLevelCommand> commands;
  std::vector<policy::DriveDecision> cil_decisions;
  bool saw_privileged_state = false;

 private:
  static policy::ExpertConfig Expert() {
    policy::ExpertConfig config;
    config.target_speed_mps = 0.5;
    return config;
  }
  policy::ExpertDriver expert_;
  std::unique_ptr<policy::CilPolicy> cil_;
};

TEST(ClosedLoopCil, TheRouteCommandTurnsRightBeforeTheJunctionAndNoPrivilegedStateIsGiven) {
  const LoopConfig config = TurnsWithCamera(6.0);
  const scenario::Route route = ClosedLoop(config).route();  // the loop's own route, to track
  auto recording = std::make_unique<RecordingDriver>(route, MakeCil());
  RecordingDriver* driver = recording.get();
  ClosedLoop loop(config, std::move(recording));
  int frames = 0;
  CameraPipeline pipeline(loop, CameraPipelineConfig{}, FeedTo(loop, frames));
  while (loop.Step(&pipeline)) {
  }
  ASSERT_FALSE(driver->commands.empty());
  // Follow lane from the start (2.2 m before x_west, announced 1.5 m before it), then right.
  EXPECT_EQ(driver->commands.front(), policy::HighLevelCommand::kFollowLane);
  const auto right = std::find(driver->commands.begin(), driver->commands.end(), policy::HighLevelCommand::kRight);
  EXPECT_NE(right, driver->commands.end()) << "the route command never turned right within 6 s";
  EXPECT_EQ(loop.route_progress().command(), driver->commands.back());
  EXPECT_FALSE(driver->saw_privileged_state);
  // The network decided on the command it was given once frames came.
  ASSERT_EQ(driver->cil_decisions.size(), driver->commands.size());
  const std::size_t at_right = static_cast<std::size_t>(right - driver->commands.begin());
  EXPECT_EQ(driver->cil_decisions[at_right].reason, "cil right");
  EXPECT_EQ(driver->cil_decisions[at_right].command, policy::HighLevelCommand::kRight);
}

}  // namespace
}  // namespace svr::eval
