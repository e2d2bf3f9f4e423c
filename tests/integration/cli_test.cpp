// End-to-end tests of the programs: svr_demo_sensors publishes, `svr` inspects, as separate
// processes on a private domain, the way a user runs them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <dirent.h>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "generated_block.h"
#include "test_domain.h"
#include "test_process.h"

namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;

const std::string kSvr = std::string(SVR_BINARY_DIR) + "/tools/svr/svr";
const std::string kDemo = std::string(SVR_BINARY_DIR) + "/tools/demo_sensors/svr_demo_sensors";
const std::string kDemoConfig = std::string(SVR_SOURCE_DIR) + "/deploy/config/demo_sensors.yaml";

using Result = svr::testing::CommandResult;
using svr::testing::RunCommand;
using Process = svr::testing::ChildProcess;

/// True if some live process has the segment /dev/shm/@p name mapped (in use, not a leak).
/// A segment's "<name>_el" lock file counts as in use when its segment is.
bool IsMappedByAnyProcess(std::string name) {
  const std::string lock_suffix = "_el";
  if (name.size() > lock_suffix.size() && name.compare(name.size() - lock_suffix.size(), lock_suffix.size(), lock_suffix) == 0) {
    name.resize(name.size() - lock_suffix.size());
  }
  const std::string needle = "/dev/shm/" + name;
  DIR* proc = ::opendir("/proc");
  if (proc == nullptr) return false;
  bool mapped = false;
  while (dirent* entry = ::readdir(proc)) {
    if (entry->d_name[0] < '0' || entry->d_name[0] > '9') continue;
    std::ifstream maps(std::string("/proc/") + entry->d_name + "/maps");
    for (std::string line; !mapped && std::getline(maps, line);) mapped = line.find(needle) != std::string::npos;
    if (mapped) break;
  }
  ::closedir(proc);
  return mapped;
}

std::set<std::string> SharedMemoryFiles() {
  std::set<std::string> names;
  if (DIR* dir = ::opendir("/dev/shm")) {
    while (dirent* entry = ::readdir(dir)) {
      const std::string name = entry->d_name;
      // Fast DDS's per-port files are shared, reusable and kept by design; segments are not.
      if (name.rfind("fastrtps_", 0) == 0 && name.rfind("fastrtps_port", 0) != 0) names.insert(name);
    }
    ::closedir(dir);
  }
  return names;
}

class CliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { svr::testing::UsePrivateDomain(); }
};

TEST_F(CliTest, TopicListShowsRos2TypeNamesAndCounts) {
  Process demo({kDemo, "--config", kDemoConfig, "--duration", "30"});
  // A loaded machine may take a while to start the demo: list until it shows up (bounded).
  Result list;
  for (int attempt = 0; attempt < 10 && list.output.find("/svr/demo/lidar/points") == std::string::npos; ++attempt) {
    list = RunCommand(kSvr + " topic list --wait 2");
  }
  EXPECT_EQ(list.exit_code, 0) << list.output;
  EXPECT_THAT(list.output, MatchesRegex("(.|\n)*/svr/demo/imu +sensor_msgs/msg/Imu +1 +0\n(.|\n)*"));
  EXPECT_THAT(list.output, MatchesRegex("(.|\n)*/svr/demo/lidar/points +sensor_msgs/msg/PointCloud2 +1 +0\n(.|\n)*"));
  EXPECT_THAT(list.output, HasSubstr("/svr/heartbeat"));

  // Each `svr` process discovers the domain afresh: on a loaded machine allow it a few tries.
  Result nodes;
  for (int attempt = 0; attempt < 5 && nodes.output.find("svr_demo_sensors") == std::string::npos; ++attempt) {
    nodes = RunCommand(kSvr + " node list --wait 2");
  }
  EXPECT_THAT(nodes.output, HasSubstr("svr_demo_sensors"));
}

TEST_F(CliTest, TopicEchoDecodesImuAndPointCloud2) {
  Process demo({kDemo, "--config", kDemoConfig, "--duration", "20"});
  const Result imu = RunCommand(kSvr + " topic echo /svr/demo/imu --count 2 --timeout 20");
  EXPECT_EQ(imu.exit_code, 0) << imu.output;
  EXPECT_THAT(imu.output, HasSubstr("  frame_id: imu_link\n"));
  EXPECT_THAT(imu.output, HasSubstr("angular_velocity:\n  x: 0.0\n  y: 0.0\n  z: 0.3\n"));
  EXPECT_THAT(imu.output, HasSubstr("linear_acceleration_covariance: [0.0001, 0.0, 0.0, 0.0, 0.0001,"));

  const Result cloud = RunCommand(kSvr + " topic echo /svr/demo/lidar/points --count 1 --timeout 20");
  EXPECT_EQ(cloud.exit_code, 0) << cloud.output;
  EXPECT_THAT(cloud.output, HasSubstr("width: 28800\n"));
  EXPECT_THAT(cloud.output, HasSubstr("- name: ring\n  offset: 16\n  datatype: 4\n"));
  EXPECT_THAT(cloud.output, HasSubstr("data: <633600 x uint8: "));
}

TEST_F(CliTest, TopicHzAndBwMeasureTheStream) {
  Process demo({kDemo, "--config", kDemoConfig, "--duration", "20"});
  const Result hz = RunCommand(kSvr + " topic hz /svr/demo/imu --duration 3 --timeout 20");
  EXPECT_EQ(hz.exit_code, 0) << hz.output;
  // Configured at 200 Hz; a shared 2-core machine may jitter, not halve it.
  double rate = 0;
  const auto at = hz.output.rfind("average rate: ");
  ASSERT_NE(at, std::string::npos) << hz.output;
  rate = std::stod(hz.output.substr(at + 14));
  EXPECT_GT(rate, 150.0);
  EXPECT_LT(rate, 250.0);

  const Result bw = RunCommand(kSvr + " topic bw /svr/demo/lidar/points --duration 3 --timeout 20");
  EXPECT_EQ(bw.exit_code, 0) << bw.output;
  // 28800 points x 22 B = 633600 B of data plus ~190 B of header and field descriptions.
  EXPECT_THAT(bw.output, HasSubstr("Message size mean: 633.79 KB"));
}

TEST_F(CliTest, EchoOfAMissingTopicFailsWithAClearMessage) {
  const Result echo = RunCommand(kSvr + " topic echo /svr/nothing/here --timeout 1");
  EXPECT_NE(echo.exit_code, 0);
  EXPECT_THAT(echo.output, HasSubstr("no writer of /svr/nothing/here seen on domain"));
}

// An echo whose writer is killed (its discovery entry stale until the lease runs out) waited
// forever for the rest of its --count: each next sample gets --timeout, then it fails.
TEST_F(CliTest, EchoWhoseWriterIsKilledEndsAfterTheTimeout) {
  const std::string profile = svr::testing::WriteUdpOnlyProfile(::testing::TempDir() + "/svr_cli_echo_udp_only.xml");
  ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", profile.c_str(), 1);  // for the child only: no shared memory left
  Process demo({kDemo, "--config", kDemoConfig, "--duration", "60"});
  ::unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  std::thread killer([&] {
    std::this_thread::sleep_for(6s);
    demo.StopWith(SIGKILL);
  });
  const auto start = std::chrono::steady_clock::now();
  const Result echo = RunCommand("timeout 60 " + kSvr + " topic echo /svr/demo/imu --count 100000000 --timeout 3");
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  killer.join();
  EXPECT_EQ(echo.exit_code, 1) << echo.output.substr(echo.output.size() > 2000 ? echo.output.size() - 2000 : 0);
  EXPECT_THAT(echo.output, HasSubstr("no sample of /svr/demo/imu for 3000 ms after"));
  EXPECT_THAT(echo.output, HasSubstr("its writer may be gone"));
  EXPECT_LT(elapsed_s, 40.0) << "the echo outlived its writer";
}

TEST_F(CliTest, BadConfigExitsNonZeroNamingFileKeyAndExpectedType) {
  const std::string path = ::testing::TempDir() + "/bad_demo.yaml";
  std::ofstream(path) << "imu:\n  rate_hz: fast\nlidar:\n  beams: 16\n";
  const Result wrong_type = RunCommand(kDemo + " --config " + path + " --duration 1");
  EXPECT_EQ(wrong_type.exit_code, 2) << wrong_type.output;
  EXPECT_THAT(wrong_type.output, HasSubstr(path));
  EXPECT_THAT(wrong_type.output, HasSubstr("'imu.rate_hz'"));
  EXPECT_THAT(wrong_type.output, HasSubstr("expected a number"));

  std::ofstream(path) << "imu:\n  rate_hz: 100\n  rat_hz: 5\nlidar:\n  beams: 16\n";
  const Result unknown = RunCommand(kDemo + " --config " + path + " --duration 1");
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_THAT(unknown.output, HasSubstr("unknown key 'imu.rat_hz' (line 3)"));
}

// A usage error exits 2 in every program: the units' RestartPreventExitStatus=2 stops a
// restart loop only then (CLI11's own codes are 105-109), and scripts test for it.
TEST(ExitCodes, EveryProgramExitsTwoForAUsageError) {
  const std::string services = std::string(SVR_BINARY_DIR) + "/services/";
  const std::vector<std::string> programs = {
      services + "sensor_gateway/node/svr_sensor_gateway", services + "colocation/node/svr_colocation",
      services + "virtual_world/node/svr_virtual_world",   services + "synthesis/node/svr_synthesis",
      services + "policy/node/svr_policy",                 services + "recorder/node/svr_recorder",
      kDemo};
  for (const std::string& program : programs) {
    for (const std::string& arguments :
         {std::string("--no-such-option"), std::string("--config /nonexistent/svr.yaml"),
          "--config " + ::testing::TempDir(), std::string("--log-level loud")}) {
      const Result result = RunCommand("timeout 20 " + program + " " + arguments);
      EXPECT_EQ(result.exit_code, 2) << program << " " << arguments << ":\n" << result.output;
    }
    EXPECT_EQ(RunCommand("timeout 20 " + program + " --help").exit_code, 0) << program;
  }
  for (const char* rtf : {"nan", "-3", "1e30"}) {  // ran at factor 1
    const Result result = RunCommand("timeout 20 " + programs[0] + " --rtf " + rtf);
    EXPECT_EQ(result.exit_code, 2) << "--rtf " << rtf << ":\n" << result.output;
  }
  const std::string world = std::string(SVR_SOURCE_DIR) + "/deploy/worlds/agx_indoor.yaml";
  for (const std::string& arguments :
       {std::string("topic list --no-such-option"), std::string("no-such-command"), "world render " + world + " --x nan",
        "world render " + world + " --yaw 1e30", "world render " + world + " --y inf", std::string("world render"),
        // Seconds past int64 nanoseconds played everything, copied nothing or printed nonsense.
        "bag play " + ::testing::TempDir() + " --start-offset 1e10", "bag play " + ::testing::TempDir() + " --rate 1e-300",
        "bag filter " + ::testing::TempDir() + " /tmp/x --end 1e300", "bag export " + ::testing::TempDir() + " /tmp/x --start nan",
        std::string("topic echo /x --count -1"), std::string("topic hz /x --duration -1"),
        std::string("topic list --wait -5")}) {
    const Result result = RunCommand("timeout 20 " + kSvr + " " + arguments);
    EXPECT_EQ(result.exit_code, 2) << "svr " << arguments << ":\n" << result.output;
  }
  const Result nan = RunCommand("timeout 20 " + kSvr + " world render " + world + " --x nan");
  EXPECT_THAT(nan.output, HasSubstr("--x: must be a finite number in"));
}

TEST_F(CliTest, DocsParametersPrintsEachReadmesTable) {
  const std::string source = SVR_SOURCE_DIR;
  for (const std::string service : {"sensor_gateway", "colocation", "virtual_world", "synthesis", "policy", "recorder"}) {
    const Result docs = RunCommand(kSvr + " docs parameters " + service + " --source-dir " + source);
    EXPECT_EQ(docs.exit_code, 0) << docs.output;
    EXPECT_EQ(docs.output, svr::testing::GeneratedBlock(source + "/services/" + service + "/README.md",
                                                        "svr docs parameters " + service));
  }
}

TEST_F(CliTest, DocsParametersOutsideTheSourceTreeSaysWhatToDo) {
  const Result docs = RunCommand(kSvr + " docs parameters policy --source-dir " + ::testing::TempDir());
  EXPECT_NE(docs.exit_code, 0);
  EXPECT_THAT(docs.output, HasSubstr("has no deploy/config: run in the source tree or give --source-dir"));
}

TEST_F(CliTest, SigtermStopsCleanlyWithoutLeakingSharedMemory) {
  const std::set<std::string> before = SharedMemoryFiles();
  Process demo({kDemo, "--config", kDemoConfig});
  const Result hz = RunCommand(kSvr + " topic hz /svr/demo/imu --duration 1 --timeout 20");  // it is really running
  EXPECT_EQ(hz.exit_code, 0) << hz.output;
  EXPECT_EQ(demo.StopWith(SIGTERM), 0);
  // New segment files that no process maps are leaks; ones mapped by other tests running in
  // parallel are in use. A parallel process creates its file a moment before it maps it and
  // removes it a moment after unmapping it, so a candidate is a leak only if it is still there,
  // unmapped, a second later: a real leak stays forever.
  std::set<std::string> candidates;
  for (const auto& name : SharedMemoryFiles()) {
    if (before.count(name) == 0 && !IsMappedByAnyProcess(name)) candidates.insert(name);
  }
  std::set<std::string> leaked;
  if (!candidates.empty()) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    const std::set<std::string> now = SharedMemoryFiles();
    for (const auto& name : candidates) {
      if (now.count(name) > 0 && !IsMappedByAnyProcess(name)) leaked.insert(name);
    }
  }
  EXPECT_TRUE(leaked.empty()) << "left in /dev/shm: " << *leaked.begin();
}

}  // namespace
