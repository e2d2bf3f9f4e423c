// Commands (svr/cil/command.h): CIL's numbers, the branch of each, and the one mapping from
// the route planner's scenario::HighLevelCommand and its wire values.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>

#include "svr/cil/command.h"

namespace svr::cil {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(Command, HasCilsNumbers) {
  EXPECT_EQ(static_cast<int>(Command::kFollowLane), 2);
  EXPECT_EQ(static_cast<int>(Command::kLeft), 3);
  EXPECT_EQ(static_cast<int>(Command::kRight), 4);
  EXPECT_EQ(static_cast<int>(Command::kStraight), 5);
}

TEST(Command, EachSelectsItsOwnBranch) {
  EXPECT_EQ(BranchIndex(Command::kFollowLane), 0);
  EXPECT_EQ(BranchIndex(Command::kLeft), 1);
  EXPECT_EQ(BranchIndex(Command::kRight), 2);
  EXPECT_EQ(BranchIndex(Command::kStraight), 3);
  for (int branch = 0; branch < kCommandCount; ++branch) {
    EXPECT_EQ(BranchIndex(CommandOfBranch(branch)), branch);
    EXPECT_EQ(BranchIndex(kCommands[static_cast<std::size_t>(branch)]), branch);
  }
  EXPECT_THAT([] { CommandOfBranch(4); }, ThrowsMessage<std::invalid_argument>(HasSubstr("branch index 4")));
  EXPECT_THROW(CommandOfBranch(-1), std::invalid_argument);
}

TEST(Command, ReadsCilNumbers) {
  for (const Command command : kCommands) EXPECT_EQ(CommandFromCilNumber(static_cast<int>(command)), command);
  EXPECT_THAT([] { CommandFromCilNumber(1); }, ThrowsMessage<std::invalid_argument>(HasSubstr("1 is not a CIL command")));
  EXPECT_THROW(CommandFromCilNumber(6), std::invalid_argument);
}

TEST(FromHighLevelCommand, MapsTheRoutePlannersCommands) {
  EXPECT_EQ(FromHighLevelCommand(scenario::HighLevelCommand::kFollowLane), Command::kFollowLane);
  EXPECT_EQ(FromHighLevelCommand(scenario::HighLevelCommand::kLeft), Command::kLeft);
  EXPECT_EQ(FromHighLevelCommand(scenario::HighLevelCommand::kRight), Command::kRight);
  EXPECT_EQ(FromHighLevelCommand(scenario::HighLevelCommand::kStraight), Command::kStraight);
  EXPECT_THROW(FromHighLevelCommand(static_cast<scenario::HighLevelCommand>(9)), std::invalid_argument);
}

TEST(FromHighLevelCommand, KeepsTheNamesOfTheRoutePlanner) {
  for (const Command command : kCommands) {
    const auto route = static_cast<scenario::HighLevelCommand>(BranchIndex(command));
    EXPECT_EQ(FromHighLevelCommand(route), command);
    EXPECT_EQ(std::string(ToString(command)), scenario::ToString(route));
  }
}

TEST(FromRouteCommandValue, ReadsTheDatasetAndMessageValues) {
  // 0 follow lane, 1 left, 2 right, 3 straight: DriveCommand_Constants::COMMAND_*.
  EXPECT_EQ(FromRouteCommandValue(0), Command::kFollowLane);
  EXPECT_EQ(FromRouteCommandValue(1), Command::kLeft);
  EXPECT_EQ(FromRouteCommandValue(2), Command::kRight);
  EXPECT_EQ(FromRouteCommandValue(3), Command::kStraight);
  EXPECT_THAT([] { FromRouteCommandValue(4); }, ThrowsMessage<std::invalid_argument>(HasSubstr("4 is not a route command")));
  EXPECT_THROW(FromRouteCommandValue(-1), std::invalid_argument);
}

}  // namespace
}  // namespace svr::cil
