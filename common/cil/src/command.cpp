#include "svr/cil/command.h"

#include <stdexcept>
#include <string>

namespace svr::cil {

namespace {

constexpr int kFirstCilNumber = static_cast<int>(Command::kFollowLane);

}  // namespace

int BranchIndex(Command command) { return static_cast<int>(command) - kFirstCilNumber; }

Command CommandOfBranch(int branch_index) {
  if (branch_index < 0 || branch_index >= kCommandCount) {
    throw std::invalid_argument("CommandOfBranch: branch index " + std::to_string(branch_index) +
                                " is not in [0, " + std::to_string(kCommandCount) + ")");
  }
  return kCommands[static_cast<std::size_t>(branch_index)];
}

Command CommandFromCilNumber(int cil_number) {
  const int branch = cil_number - kFirstCilNumber;
  if (branch < 0 || branch >= kCommandCount) {
    throw std::invalid_argument("CommandFromCilNumber: " + std::to_string(cil_number) +
                                " is not a CIL command (2 follow lane, 3 left, 4 right, 5 straight)");
  }
  return kCommands[static_cast<std::size_t>(branch)];
}

Command FromHighLevelCommand(scenario::HighLevelCommand command) {
  switch (command) {
    case scenario::HighLevelCommand::kFollowLane:
      return Command::kFollowLane;
    case scenario::HighLevelCommand::kLeft:
      return Command::kLeft;
    case scenario::HighLevelCommand::kRight:
      return Command::kRight;
    case scenario::HighLevelCommand::kStraight:
      return Command::kStraight;
  }
  throw std::invalid_argument("FromHighLevelCommand: " + std::to_string(static_cast<int>(command)) +
                              " is not a scenario::HighLevelCommand");
}

Command FromRouteCommandValue(int value) {
  if (value < 0 || value > static_cast<int>(scenario::HighLevelCommand::kStraight)) {
    throw std::invalid_argument("FromRouteCommandValue: " + std::to_string(value) +
                                " is not a route command (0 follow lane, 1 left, 2 right, 3 straight)");
  }
  return FromHighLevelCommand(static_cast<scenario::HighLevelCommand>(value));
}

const char* ToString(Command command) {
  switch (command) {
    case Command::kFollowLane:
      return "follow_lane";
    case Command::kLeft:
      return "left";
    case Command::kRight:
      return "right";
    case Command::kStraight:
      return "straight";
  }
  return "unknown";
}

}  // namespace svr::cil
