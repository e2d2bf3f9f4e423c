#include "svr/eval/colocation_evaluation.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <sstream>

#include <Eigen/Geometry>

#include "svr/colocation/vr_matching.h"
#include "svr/eval/closed_loop.h"
#include "svr/geometry/so3.h"
#include "svr/sim/physical_sim.h"
#include "svr/sim/robot_sensors.h"
#include "svr/sim/scene.h"
#include "svr/vehicle/footprint.h"
#include "svr/vehicle/imu_model.h"
#include "svr/virtual_world/passthrough_colocation.h"
#include "svr/virtual_world/static_map_sampler.h"

namespace svr::eval {

namespace {

constexpr std::int64_t kStartNs = 1'000'000'000;
constexpr double kControlRateHz = 20;       // the expert, and the agents
constexpr double kStaticMapDensityM = 0.05;  // the virtual map colocation matches against
constexpr double kProgressEveryS = 5;

// The start a colocation method is given: the true start moved by the calibration error
// (x, y, yaw in V), the rotation about the robot, as a misplaced start would be.
Eigen::Isometry3d MisplacedStart(const Eigen::Isometry3d& X_virtual_base_true, const Eigen::Vector3d& error) {
  Eigen::Isometry3d X_start = X_virtual_base_true;
  X_start.linear() = Eigen::AngleAxisd(error.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix() * X_virtual_base_true.linear();
  X_start.translation() += Eigen::Vector3d(error.x(), error.y(), 0);
  return X_start;
}

double WrapAngle(double a) { return std::remainder(a, 2 * M_PI); }

// A published pose stream, held between samples (what a subscriber last got).
class PublishedPoses {
 public:
  void Publish(std::int64_t t_ns, const Eigen::Isometry3d& X) {
    poses_.push_back({t_ns, X});
    while (poses_.size() > 4000) poses_.pop_front();  // 20 s at 200 Hz
  }
  std::optional<Eigen::Isometry3d> At(std::int64_t t_ns) const {
    for (auto it = poses_.rbegin(); it != poses_.rend(); ++it) {
      if (it->first <= t_ns) return it->second;
    }
    return std::nullopt;
  }

 private:
  std::deque<std::pair<std::int64_t, Eigen::Isometry3d>> poses_;
};

struct MethodRun {
  const Method* method = nullptr;
  std::unique_ptr<colocation::Colocation> colocation;
  std::unique_ptr<virtual_world::PassthroughColocation> passthrough;
  PublishedPoses published;
  std::vector<Eigen::Vector3d> real_estimates, real_truths;  // for the ATE
  MethodResult result;
};

class EvaluationSink : public sim::SimSink {
 public:
  EvaluationSink(std::vector<MethodRun>& runs, const sim::Scene& twin_scene, sim::LidarModel& virtual_lidar,
                 const SequenceSpec& spec)
      : runs_(runs), twin_scene_(twin_scene), virtual_lidar_(virtual_lidar), spec_(spec) {}

  std::optional<sim::GroundTruthEvent> truth;

  void OnImu(const sim::ImuEvent& event) override {
    const colocation::ImuReading reading{event.stamp_ns, event.sample.accel, event.sample.gyro};
    for (MethodRun& run : runs_) {
      if (!run.colocation) continue;
      const std::optional<colocation::PoseOutput> out = run.colocation->AddImu(reading);
      if (out && run.method->publish_at_imu_rate) run.published.Publish(out->t_ns, out->X_virtual_base);
      CollectScanReports(run);
    }
  }

  void OnLidar(const sim::LidarEvent& event) override {
    for (MethodRun& run : runs_) {
      if (!run.colocation) continue;
      run.colocation->AddScan(event.stamp_ns, event.scan.points);
      CollectScanReports(run);
    }
    const double t_s = Seconds(event.stamp_ns);
    if (t_s < spec_.rest_s || t_s < next_vr_s_) return;
    next_vr_s_ = t_s + spec_.vr_every_s;
    for (MethodRun& run : runs_) {
      // The twin's lidar, each column from the pose the method had published by then.
      bool have_pose = true;
      const auto pose_at = [&](double column_s) {
        const std::optional<Eigen::Isometry3d> X = run.published.At(kStartNs + static_cast<std::int64_t>(column_s * 1e9));
        if (!X) have_pose = false;
        return X ? *X : Eigen::Isometry3d::Identity();
      };
      const sim::LidarScanResult rendered = virtual_lidar_.Scan(twin_scene_, pose_at, t_s);
      if (!have_pose) continue;
      const colocation::VrMatchingError error = colocation::MeasureVrMatching(event.scan.points, rendered.points);
      if (error.associated > 0) run.result.vr_error_m.push_back(error.mean_m);
    }
  }

  void OnWheelOdometry(const sim::WheelOdometryEvent& event) override {
    for (MethodRun& run : runs_) {
      if (run.colocation) run.colocation->AddWheelSpeed(event.stamp_ns, event.sample.speed_m_s);
    }
  }

  void OnGroundTruth(const sim::GroundTruthEvent& event) override {
    truth = event;
    const double t_s = Seconds(event.stamp_ns);
    for (MethodRun& run : runs_) {
      if (run.passthrough) {
        virtual_world::PhysicalPoseSample sample;
        sample.t_ns = event.stamp_ns;
        sample.X_physical_base = event.X_physical_base;
        for (const virtual_world::PoseSample& out : run.passthrough->Push(sample)) {
          run.published.Publish(out.t_ns, out.X_virtual_base());
        }
      }
      if (t_s < spec_.rest_s) continue;
      const std::optional<Eigen::Isometry3d> X = run.published.At(event.stamp_ns);
      if (!X) continue;
      TimedError e;
      e.t_s = t_s;
      e.position_m = (X->translation() - event.X_virtual_base.translation()).head<2>().norm();
      e.heading_rad = std::abs(WrapAngle(geometry::YawOf(X->linear()) - geometry::YawOf(event.X_virtual_base.linear())));
      run.result.virtual_errors.push_back(e);
      if (run.colocation) {
        if (const std::optional<colocation::PoseOutput> real = run.colocation->LatestPose()) {
          run.real_estimates.push_back(real->X_odom_base.translation());
          run.real_truths.push_back(event.X_physical_base.translation());
        }
      }
    }
  }

 private:
  double Seconds(std::int64_t t_ns) const { return static_cast<double>(t_ns - kStartNs) * 1e-9; }

  void CollectScanReports(MethodRun& run) {
    for (const colocation::ScanReport& report : run.colocation->TakeScanReports()) {
      if (!report.skipped.empty()) continue;
      ++run.result.scans_processed;
      run.result.scan_wall_ms.push_back(report.wall_ms);
      if (!run.method->publish_at_imu_rate && report.pose) run.published.Publish(report.end_ns, report.pose->X_virtual_base);
    }
  }

  std::vector<MethodRun>& runs_;
  const sim::Scene& twin_scene_;
  sim::LidarModel& virtual_lidar_;
  const SequenceSpec& spec_;
  double next_vr_s_ = 0;
};

double AbsoluteTrajectoryError(const std::vector<Eigen::Vector3d>& estimates, const std::vector<Eigen::Vector3d>& truths) {
  if (estimates.size() < 3) return NAN;
  Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(estimates.size())), dst(3, static_cast<Eigen::Index>(truths.size()));
  for (std::size_t i = 0; i < estimates.size(); ++i) {
    src.col(static_cast<Eigen::Index>(i)) = estimates[i];
    dst.col(static_cast<Eigen::Index>(i)) = truths[i];
  }
  const Eigen::Matrix4d T = Eigen::umeyama(src, dst, false);
  double sum = 0;
  for (Eigen::Index i = 0; i < src.cols(); ++i) {
    sum += ((T.topLeftCorner<3, 3>() * src.col(i) + T.topRightCorner<3, 1>()) - dst.col(i)).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(src.cols()));
}

}  // namespace

colocation::ColocationConfig RobotColocationConfig() {
  colocation::ColocationConfig config;
  const vehicle::ImuNoise noise = vehicle::ImuNoise::ConsumerMems();
  config.imu.accel_noise = noise.accel_noise_density;
  config.imu.gyro_noise = noise.gyro_noise_density;
  config.imu.accel_bias_walk = noise.accel_bias_random_walk;
  config.imu.gyro_bias_walk = noise.gyro_bias_random_walk;
  const sim::LidarConfig lidar = sim::RobotLidar();
  config.X_imu_lidar = lidar.X_base_lidar;  // the sim's IMU sits at the base, axes aligned
  config.blind_radius_m = lidar.min_range_m;
  return config;
}

std::vector<Method> StandardMethods(const colocation::ColocationConfig& base) {
  std::vector<Method> methods;
  Method lis;
  lis.name = "LIS (drift term), every scan";
  lis.config = base;
  lis.config.drift_term = true;
  methods.push_back(lis);

  Method lis5 = lis;
  lis5.name = "LIS (drift term), 5 Hz";
  lis5.config.scan_rate_limit_hz = 5;
  lis5.publish_at_imu_rate = false;
  methods.push_back(lis5);

  Method lio;
  lio.name = "plain LIO";
  lio.config = base;
  lio.config.drift_term = false;
  methods.push_back(lio);

  Method gicp = lio;
  gicp.name = "LIO + GICP map alignment 2 Hz";
  gicp.config.map_alignment.method = "gicp";
  gicp.config.map_alignment.rate_hz = 2;
  methods.push_back(gicp);

  Method passthrough;
  passthrough.name = "passthrough ground truth 5 Hz";
  passthrough.kind = Method::Kind::kPassthrough;
  passthrough.passthrough_rate_hz = 5;
  methods.push_back(passthrough);

  Method truth = passthrough;
  truth.name = "reference: ground truth 100 Hz";
  truth.passthrough_rate_hz = 0;  // every ground-truth sample
  methods.push_back(truth);
  return methods;
}

ContactComparison CompareContacts(const std::vector<ContactEvent>& truth, const std::vector<ContactEvent>& method,
                                  double tolerance_s) {
  ContactComparison c;
  c.truth = static_cast<int>(truth.size());
  std::vector<bool> used(method.size(), false);
  for (const ContactEvent& t : truth) {
    bool found = false;
    for (std::size_t i = 0; i < method.size(); ++i) {
      if (used[i] || method[i].agent != t.agent || std::abs(method[i].t_s - t.t_s) > tolerance_s) continue;
      used[i] = true;
      found = true;
      c.max_time_error_s = std::max(c.max_time_error_s, std::abs(method[i].t_s - t.t_s));
      break;
    }
    if (found) ++c.matched;
    else ++c.missed;
  }
  c.spurious = static_cast<int>(std::count(used.begin(), used.end(), false));
  return c;
}

std::vector<MethodResult> RunSequence(const SequenceSpec& spec, const std::vector<Method>& methods,
                                      const std::function<void(const std::string&)>& progress) {
  LoopConfig loop_config;
  loop_config.scenario_path = spec.scenario_path;
  loop_config.as_built = spec.as_built;
  loop_config.sim.start_ns = kStartNs;
  loop_config.sim.lidar.rate_hz = spec.lidar_rate_hz;
  loop_config.sim.lidar.horizontal_samples = spec.lidar_columns;
  loop_config.sim.camera.enabled = false;
  loop_config.sim.clock.enabled = false;
  loop_config.control_rate_hz = kControlRateHz;
  loop_config.rest_s = spec.rest_s;
  loop_config.duration_s = spec.duration_s;
  loop_config.start_at_rest = true;
  loop_config.driver = spec.driver;
  ClosedLoop loop(loop_config);
  const world::World& twin = loop.twin();
  const vehicle::VehicleParams& params = loop.params();

  const sim::Scene twin_scene(twin);
  sim::LidarConfig virtual_lidar_config = loop_config.sim.lidar;
  virtual_lidar_config.range_noise_sigma_m = 0;
  virtual_lidar_config.dropout_probability = 0;
  sim::LidarModel virtual_lidar(virtual_lidar_config);
  virtual_world::StaticMapConfig map_config;
  map_config.density_m = kStaticMapDensityM;
  const virtual_world::StaticMap static_map = virtual_world::StaticMapSampler(map_config).Sample(twin, twin_scene);
  std::vector<Eigen::Vector3d> static_points;
  static_points.reserve(static_map.points.size());
  for (const Eigen::Vector3f& p : static_map.points) static_points.push_back(p.cast<double>());

  std::vector<MethodRun> runs(methods.size());
  for (std::size_t i = 0; i < methods.size(); ++i) {
    runs[i].method = &methods[i];
    runs[i].result.method = methods[i].name;
    runs[i].result.sequence = spec.name;
    if (methods[i].kind == Method::Kind::kColocation) {
      colocation::ColocationConfig config = methods[i].config;
      config.initial_X_virtual_base =
          MisplacedStart(vehicle::Pose3(loop.twin_start(), loop_config.sim.base_height_m), spec.calibration_error);
      runs[i].colocation = std::make_unique<colocation::Colocation>(config);
      runs[i].colocation->SetStaticVirtualMap(static_points);
    } else {
      virtual_world::PassthroughConfig config;
      config.X_virtual_physical = loop.physical().X_physical_virtual.inverse();
      config.output_rate_hz = methods[i].passthrough_rate_hz;
      runs[i].passthrough = std::make_unique<virtual_world::PassthroughColocation>(config);
    }
  }

  EvaluationSink sink(runs, twin_scene, virtual_lidar, spec);
  double next_progress_s = 0;
  while (loop.Step(&sink)) {
    if (loop.resting()) continue;
    const double t_s = loop.time_s();
    const Nanoseconds now_ns = loop.physical_sim().now();
    // Where each method's twin is now, against the agents (the virtual world's collision test).
    for (MethodRun& run : runs) {
      const std::optional<Eigen::Isometry3d> X_twin = run.published.At(now_ns);
      if (!X_twin) continue;
      vehicle::VehicleState twin_ego;
      twin_ego.x = X_twin->translation().x();
      twin_ego.y = X_twin->translation().y();
      twin_ego.yaw = geometry::YawOf(X_twin->linear());
      const vehicle::Footprint footprint = vehicle::FootprintOf(twin_ego, params);
      for (const scenario::AgentState& agent : loop.runner().agents()) {
        std::vector<ContactEvent>& contacts = run.result.contacts;
        const bool known = std::any_of(contacts.begin(), contacts.end(), [&](const auto& c) { return c.agent == agent.id; });
        if (!known && vehicle::Overlaps(footprint, agent.footprint)) contacts.push_back({agent.id, t_s});
      }
    }
    if (progress && t_s >= next_progress_s) {
      std::ostringstream line;
      line << spec.name << ": " << static_cast<int>(t_s) << " / " << static_cast<int>(loop.end_s()) << " s";
      progress(line.str());
      next_progress_s = t_s + kProgressEveryS;
    }
  }
  const double duration_s = loop.end_s();

  std::vector<MethodResult> results;
  for (MethodRun& run : runs) {
    run.result.seconds = duration_s - spec.rest_s;
    if (run.colocation) {
      run.result.real_ate_m = AbsoluteTrajectoryError(run.real_estimates, run.real_truths);
      run.result.final_status = colocation::ToString(run.colocation->status());
    } else {
      run.result.final_status = "ground truth";
    }
    results.push_back(std::move(run.result));
  }
  return results;
}

}  // namespace svr::eval
