// A small world for scenario tests: a straight 4-lane road along +x (lanes 0 and 1 eastbound,
// 2 and 3 westbound) with a stop line at s = 5 m governed by a light that is red for the
// first 4 s and green afterwards (for a long time), and a box beside the road.
#pragma once

#include <string>

#include "svr/world/world_loader.h"

namespace svr::scenario::testing {

inline const char* kTestWorldYaml = R"(
name: test_strip
ground: {material: ground, size_m: 40}
roads:
  - {id: avenue, points: [0, 0, 20, 0], lanes: 4, lane_width_m: 0.45}
stop_lines:
  - {id: stop_eb, road: avenue, s_m: 5.0, lanes: [0, 1]}
traffic_lights:
  - id: light_eb
    x: 5.1
    y: -1.2
    yaw_deg: 180
    stop_line: stop_eb
    phases:
      - {state: red, duration_s: 4}
      - {state: green, duration_s: 1000}
boxes:
  - {id: kiosk, x: 10, y: 3, yaw_deg: 0, size: [1, 1, 1]}
)";

inline world::World TestWorld() { return world::LoadWorldFromString(kTestWorldYaml, "test_strip.yaml"); }

}  // namespace svr::scenario::testing
