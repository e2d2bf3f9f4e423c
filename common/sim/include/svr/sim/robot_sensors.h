#pragma once

// The sensors of the robot SVR drives (an AgileX LIMO-class car), defined once: the sensor
// gateway's sim source measures the physical world with them and the virtual world renders
// the twin with the same intrinsics and mounts, so a real and a virtual frame of the same
// instant show the same view.

#include "svr/sim/camera.h"
#include "svr/sim/lidar.h"

namespace svr::sim {

/// Spinning16 at 20 Hz, mounted 5 cm ahead of and 20 cm above the rear axle; returns from
/// 0.15 m (the robot's own body is nearer).
LidarConfig RobotLidar();

/// 320 x 240 with a 70 degree horizontal field of view (principal point at the centre),
/// mounted 12 cm ahead of and 16 cm above the rear axle, pitched down 0.15 rad, like a
/// LIMO's front camera.
CameraConfig RobotCamera();

}  // namespace svr::sim
