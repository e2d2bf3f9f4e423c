#pragma once

// The high-level commands of conditional imitation learning with CIL's own numbering
// (carla-simulator/imitation-learning, coiltraine: 2 follow lane, 3 left, 4 right, 5 straight)
// and the network branch each selects. The route planner's command type is
// svr::scenario::HighLevelCommand (0..3, equal to svr_msgs DriveCommand COMMAND_*, the values
// the dataset's `command` and `route_command` columns hold); FromHighLevelCommand is the one
// mapping from it. No torch here.

#include <array>
#include <cstdint>

#include "svr/scenario/route.h"

namespace svr::cil {

/// A high-level command; the value is CIL's number for it.
enum class Command : std::uint8_t {
  kFollowLane = 2,
  kLeft = 3,
  kRight = 4,
  kStraight = 5,
};

/// Number of command branches of the network (one per Command).
inline constexpr int kCommandCount = 4;

/// Every command, in branch order.
inline constexpr std::array<Command, kCommandCount> kCommands = {Command::kFollowLane, Command::kLeft,
                                                                 Command::kRight, Command::kStraight};

/// The branch of @p command: 0 follow lane, 1 left, 2 right, 3 straight (CIL number - 2).
int BranchIndex(Command command);

/// The command whose branch is @p branch_index.
/// @throws std::invalid_argument naming the index when it is outside [0, kCommandCount).
Command CommandOfBranch(int branch_index);

/// The command of CIL number @p cil_number.
/// @throws std::invalid_argument naming the number when it is not 2, 3, 4 or 5.
Command CommandFromCilNumber(int cil_number);

/// The route planner's command as a CIL command (follow lane, left, right, straight alike).
/// @throws std::invalid_argument naming the value for one outside the enum.
Command FromHighLevelCommand(scenario::HighLevelCommand command);

/// The route planner's command as the value of a dataset's `command` / `route_command`
/// column or a DriveCommand's `command` field (0..3).
/// @throws std::invalid_argument naming the value when it is not 0, 1, 2 or 3.
Command FromRouteCommandValue(int value);

/// "follow_lane", "left", "right", "straight" (as scenario::ToString names them).
const char* ToString(Command command);

}  // namespace svr::cil
