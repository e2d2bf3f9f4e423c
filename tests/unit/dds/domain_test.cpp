#include "svr/dds/domain.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>

namespace svr::dds {
namespace {

using ::testing::HasSubstr;

class DomainIdFromEnvironmentTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::unsetenv("SVR_DOMAIN_ID");
    ::unsetenv("ROS_DOMAIN_ID");
  }
};

TEST_F(DomainIdFromEnvironmentTest, DefaultsToZero) { EXPECT_EQ(DomainIdFromEnvironment(), 0); }

TEST_F(DomainIdFromEnvironmentTest, FallsBackToRosDomainId) {
  ::setenv("ROS_DOMAIN_ID", "42", 1);
  EXPECT_EQ(DomainIdFromEnvironment(), 42);
}

TEST_F(DomainIdFromEnvironmentTest, SvrDomainIdWins) {
  ::setenv("ROS_DOMAIN_ID", "42", 1);
  ::setenv("SVR_DOMAIN_ID", "7", 1);
  EXPECT_EQ(DomainIdFromEnvironment(), 7);
}

TEST_F(DomainIdFromEnvironmentTest, RejectsNonIntegersAndOutOfRangeNamingTheVariable) {
  for (const char* bad : {"abc", "12x", "-1", "233", "1.5"}) {
    ::setenv("SVR_DOMAIN_ID", bad, 1);
    try {
      DomainIdFromEnvironment();
      ADD_FAILURE() << "accepted " << bad;
    } catch (const std::invalid_argument& error) {
      EXPECT_THAT(error.what(), HasSubstr(std::string("SVR_DOMAIN_ID='") + bad + "'"));
      EXPECT_THAT(error.what(), HasSubstr("[0, 232]"));
    }
  }
}

}  // namespace
}  // namespace svr::dds
