#pragma once

// Experiment 1 of the paper on the simulated robot: the expert drives a scenario in the
// physical stand-in world (from ground truth, so every method sees the same drive); each
// colocation method gets the same IMU and lidar stream and publishes virtual poses as the
// service would; the twin's noise-free lidar is rendered from each method's published pose at
// the real scan's column times (what the virtual world would show), and compared with the
// real scan (VR matching error); published poses are compared with the ground truth.
// The drive is one run of the loop harness (closed_loop.h), the methods its sink.
// Used by svr_bench_colocation and the evaluation tests. No DDS.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <cmath>
#include <Eigen/Core>

#include "svr/colocation/colocation.h"

namespace svr::eval {

struct Method {
  std::string name;
  enum class Kind { kColocation, kPassthrough } kind = Kind::kColocation;
  colocation::ColocationConfig config;          ///< kColocation (initial_X_virtual_base is set per sequence)
  bool publish_at_imu_rate = true;  ///< false: the twin gets a pose only at scan updates
  double passthrough_rate_hz = 5;   ///< kPassthrough: ground truth through the true calibration
};

struct SequenceSpec {
  std::string name;
  std::string scenario_path;
  double duration_s = 0;       ///< 0: the scenario's duration
  double rest_s = 1.0;         ///< the robot stands still first (IMU initialisation)
  double lidar_rate_hz = 50;   ///< the robot's 16-beam lidar, spun at this rate
  int lidar_columns = 720;
  double vr_every_s = 0.1;     ///< VR matching sampled this often
  /// The offline calibration's error: colocation starts from the true virtual start pose
  /// moved by (x, y) m and yaw rad in V (0.3 m and 2 deg by default, the case).
  Eigen::Vector3d calibration_error = Eigen::Vector3d(0.18, -0.24, 2.0 * M_PI / 180.0);
  /// false: the physical world is the twin moved by the calibration offset only, without
  /// its per-object errors, removed or added objects (isolates the estimator's own error).
  bool as_built = true;
  /// The policy that drives: "expert" (avoids the agents) or "cruise" (blind to them: the
  /// scenario's collisions happen, and each method's twin must meet the agents too).
  std::string driver = "expert";
};

/// The first contact of the twin's footprint (at the method's published pose) with an agent.
struct ContactEvent {
  std::string agent;
  double t_s = 0;  ///< since the sequence start
};

struct TimedError {
  double t_s = 0;  ///< since the sequence start
  double position_m = 0;
  double heading_rad = 0;
};

struct MethodResult {
  std::string method;
  std::string sequence;
  std::vector<double> vr_error_m;          ///< per sampled scan: mean over its virtual points
  std::vector<TimedError> virtual_errors;  ///< published virtual pose vs truth, at ground-truth times
  std::optional<double> real_ate_m;        ///< after a rigid alignment; none for passthrough
  std::vector<double> scan_wall_ms;        ///< per processed scan
  std::size_t scans_processed = 0;
  double seconds = 0;                      ///< simulated time evaluated (after the rest)
  std::string final_status;
  std::vector<ContactEvent> contacts;      ///< first contact per agent, in time order
};

/// How a method's contacts compare with the ground truth's: a truth contact is matched when
/// the method touched the same agent within @p tolerance_s of it.
struct ContactComparison {
  int truth = 0;
  int matched = 0;
  int missed = 0;     ///< truth contacts without a match
  int spurious = 0;   ///< the method's contacts without a truth contact
  double max_time_error_s = 0;  ///< over the matched ones
};
ContactComparison CompareContacts(const std::vector<ContactEvent>& truth, const std::vector<ContactEvent>& method,
                                  double tolerance_s);

/// The robot's colocation config: extrinsics from svr::sim::RobotLidar(), IMU noise of the
/// sim's consumer MEMS model, defaults elsewhere.
colocation::ColocationConfig RobotColocationConfig();

/// The five methods of the issue: LIS (drift term) at every scan, LIS at 5 Hz, plain LIO,
/// LIO + GICP map alignment at 2 Hz, passthrough ground truth at 5 Hz; plus the ground truth
/// at its full rate as the floor of the metrics (noise and the worlds' real differences).
std::vector<Method> StandardMethods(const colocation::ColocationConfig& base);

/// Runs one sequence for all methods at once (one simulation). @p progress gets a line now
/// and then. @throws what the world, scenario and sim loaders throw.
std::vector<MethodResult> RunSequence(const SequenceSpec& spec, const std::vector<Method>& methods,
                                      const std::function<void(const std::string&)>& progress = {});

}  // namespace svr::eval
