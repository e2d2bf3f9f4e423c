// `cmake --install` and the Debian package (cmake/SvrInstall.cmake): every part lands in its
// FHS place in a scratch root (DESTDIR), the systemd units pass `systemd-analyze verify`, the
// installed configuration names installed files, and an installed service talks sd_notify.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "scratch_dir.h"
#include "test_domain.h"
#include "test_process.h"

namespace svr::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string kBin = SVR_BINARY_DIR;
const std::string kSrc = SVR_SOURCE_DIR;

std::vector<std::string> Split(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// The services this build has executables for (tests/integration/CMakeLists.txt).
const std::vector<std::string> kServices = Split(SVR_INSTALLED_SERVICES);

std::string UnitOf(const std::string& service) {
  std::string unit = "svr-" + service;
  std::replace(unit.begin(), unit.end(), '_', '-');
  return unit + ".service";
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Installs the build tree with prefix /usr into @p root, as a package would.
void InstallInto(const fs::path& root) {
  const CommandResult install =
      RunCommand("DESTDIR=" + root.string() + " cmake --install " + kBin + " --prefix /usr");
  ASSERT_EQ(install.exit_code, 0) << install.output;
}

/// The systemd unit files of an installed tree, by absolute path.
std::vector<fs::path> UnitFiles(const fs::path& root) {
  std::vector<fs::path> units;
  for (const auto& entry : fs::directory_iterator(root / "usr/lib/systemd/system")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("svr-", 0) == 0) units.push_back(entry.path());
  }
  std::sort(units.begin(), units.end());
  return units;
}

/// systemd-analyze verify --root needs what the units refer to beyond the package: systemd's
/// own units (sysinit.target, ...) and the commands the package does not ship (/bin/sh, the
/// fastdds tool). Copies them from this machine into @p root.
void AddSystemBaseTo(const fs::path& root) {
  const CommandResult base = RunCommand(
      "set -e; cd " + root.string() +
      "; [ -e bin ] || ln -s usr/bin bin; [ -e lib ] || ln -s usr/lib lib; mkdir -p usr/bin usr/lib/systemd/system"
      "; cp -L /bin/sh usr/bin/sh; cp -L \"$(command -v fastdds)\" usr/bin/fastdds"
      "; cp -rn /lib/systemd/system/. usr/lib/systemd/system/");
  ASSERT_EQ(base.exit_code, 0) << "cannot prepare the verification root (is fastdds-tools installed?)\n"
                               << base.output;
}

/// `systemd-analyze verify` of @p units in @p root: everything it says (it warns on stderr
/// and still exits 0 for unknown keys and bad values, so any output is a failure).
CommandResult Verify(const fs::path& root, const std::vector<fs::path>& units) {
  std::string command = "systemd-analyze verify --root=" + root.string();
  for (const fs::path& unit : units) command += " " + unit.string();
  return RunCommand(command);
}

TEST(InstallIntoScratchRoot, PutsEveryPartInItsFhsPlace) {
  const svr::testing::ScratchDir root("svr_install_", "fhs");
  InstallInto(root.root());
  std::vector<std::string> expected = {
      "usr/bin/svr",
      "usr/lib/systemd/system/svr-robot.target",
      "usr/lib/systemd/system/svr-workstation.target",
      "usr/lib/systemd/system/svr-discovery-server.service",
      "usr/lib/sysctl.d/60-svr-fastdds.conf",
      "usr/lib/sysusers.d/svr.conf",
      "etc/svr/svr.env",
      "etc/svr/discovery_server.env",
      "etc/svr/fastdds/single_host.xml",
      "etc/svr/fastdds/two_hosts.xml",
      "etc/svr/fastdds/two_hosts_unicast.xml",
      "etc/svr/fastdds/discovery_client.xml",
      "usr/share/svr/scenarios/cut_in.yaml",
      "usr/share/svr/worlds/mocam_city.yaml",
      "usr/share/svr/worlds/mocam_city.physical.yaml",
      "usr/share/doc/svr/README.md",
  };
  ASSERT_FALSE(kServices.empty());
  for (const std::string& service : kServices) {
    expected.push_back("usr/bin/svr_" + service);
    expected.push_back("usr/lib/systemd/system/" + UnitOf(service));
    expected.push_back("etc/svr/" + service + ".env");
    expected.push_back("etc/svr/" + service + ".yaml");
  }
  for (const std::string& file : expected) {
    EXPECT_TRUE(fs::is_regular_file(root.root() / file)) << file << " is not installed";
  }
  for (const std::string& service : kServices) {
    const fs::path binary = root.root() / ("usr/bin/svr_" + service);
    EXPECT_EQ(::access(binary.c_str(), X_OK), 0) << binary << " is not executable";
  }
  // Nothing of the build machine leaks into the units: every path is an installed one.
  for (const fs::path& unit : UnitFiles(root.root())) {
    const std::string text = ReadFile(unit);
    EXPECT_EQ(text.find(kSrc), std::string::npos) << unit << " names the source tree";
    EXPECT_FALSE(std::regex_search(text, std::regex("@[A-Z_]+@"))) << unit << " has an unconfigured @PLACEHOLDER@";
  }
  // The targets pull in exactly the services of their host.
  const std::string robot = ReadFile(root.root() / "usr/lib/systemd/system/svr-robot.target");
  const std::string workstation = ReadFile(root.root() / "usr/lib/systemd/system/svr-workstation.target");
  for (const std::string& service : kServices) {
    const bool on_robot = service == "sensor_gateway" || service == "policy";
    EXPECT_EQ(robot.find(UnitOf(service)) != std::string::npos, on_robot) << UnitOf(service) << " in svr-robot.target";
    EXPECT_EQ(workstation.find(UnitOf(service)) != std::string::npos, !on_robot)
        << UnitOf(service) << " in svr-workstation.target";
  }
}

TEST(InstallIntoScratchRoot, InstalledConfigsNameOnlyInstalledFiles) {
  const svr::testing::ScratchDir root("", "svr_install_paths");
  InstallInto(root.root());
  // Every absolute path in a config or env file that belongs to the package must exist in it.
  const std::regex package_path(R"((/(usr|etc)/[A-Za-z0-9_./-]*svr[A-Za-z0-9_./-]*\.(yaml|xml)))");
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(root.root() / "etc/svr")) {
    if (!entry.is_regular_file()) continue;
    const std::string text = ReadFile(entry.path());
    EXPECT_EQ(text.find("../scenarios/"), std::string::npos) << entry.path() << " still names the source layout";
    for (std::sregex_iterator match(text.begin(), text.end(), package_path), end; match != end; ++match) {
      const std::string path = (*match)[1];
      EXPECT_TRUE(fs::exists(root.root() / path.substr(1))) << entry.path() << " names " << path
                                                           << ", which the package does not install";
      ++checked;
    }
  }
  EXPECT_GE(checked, 3) << "the configs name their scenario and the env files their profile";
  // And the scenario's relative world paths resolve next to it.
  const std::string scenario = ReadFile(root.root() / "usr/share/svr/scenarios/cut_in.yaml");
  EXPECT_THAT(scenario, HasSubstr("world: ../worlds/mocam_city.yaml"));
}

TEST(InstallIntoScratchRoot, UnitsPassSystemdAnalyzeVerifyAndSecurity) {
  const svr::testing::ScratchDir root("", "svr_install_verify");
  InstallInto(root.root());
  const std::vector<fs::path> units = UnitFiles(root.root());
  ASSERT_EQ(units.size(), kServices.size() + 3) << "one unit per service, two targets, the discovery server";
  AddSystemBaseTo(root.root());

  const CommandResult verify = Verify(root.root(), units);
  EXPECT_EQ(verify.exit_code, 0) << verify.output;
  EXPECT_EQ(verify.output, "") << "systemd-analyze verify found problems";

  // The check can fail: a misspelt key and a bad value in a copy of a unit are reported.
  const fs::path broken = root.root() / "usr/lib/systemd/system/svr-broken-copy.service";
  std::string text = ReadFile(root.root() / "usr/lib/systemd/system" / UnitOf(kServices.front()));
  text = std::regex_replace(text, std::regex("\nUser=svr"), "\nUsre=svr");
  text = std::regex_replace(text, std::regex("\nProtectSystem=strict"), "\nProtectSystem=very");
  std::ofstream(broken) << text;
  const CommandResult broken_verify = Verify(root.root(), {broken});
  EXPECT_THAT(broken_verify.output, HasSubstr("Usre"));
  EXPECT_THAT(broken_verify.output, HasSubstr("very"));
  fs::remove(broken);

  // Hardening: systemd's own exposure score, 0 (locked down) to 10; "OK" is up to 3.9. The
  // services stay below 3 (docs/deployment.md lists the scores).
  for (const fs::path& unit : units) {
    if (unit.extension() != ".service") continue;
    const CommandResult security = RunCommand("systemd-analyze security --offline=true --threshold=30 --root=" +
                                              root.root().string() + " " + unit.string());
    EXPECT_EQ(security.exit_code, 0) << unit.filename() << " exposure above 3.0:\n" << security.output;
  }
}

TEST(DebianPackage, HoldsTheInstallWithConffilesAndVerifies) {
  const svr::testing::ScratchDir out("", "svr_package");
  const CommandResult pack = RunCommand("cpack --config " + kBin + "/CPackConfig.cmake -B " + out.root().string());
  ASSERT_EQ(pack.exit_code, 0) << pack.output;
  fs::path deb;
  for (const auto& entry : fs::directory_iterator(out.root())) {
    if (entry.path().extension() == ".deb") deb = entry.path();
  }
  ASSERT_FALSE(deb.empty()) << "cpack made no .deb:\n" << pack.output;

  const CommandResult info = RunCommand("dpkg-deb --info " + deb.string());
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_THAT(info.output, HasSubstr("Package: svr"));
  EXPECT_THAT(info.output, HasSubstr("libfastrtps"));  // from dpkg-shlibdeps
  EXPECT_THAT(info.output, HasSubstr("conffiles"));
  EXPECT_THAT(info.output, HasSubstr("postinst"));
  const CommandResult conffiles = RunCommand("dpkg-deb --ctrl-tarfile " + deb.string() + " | tar -xO ./conffiles");
  EXPECT_THAT(conffiles.output, HasSubstr("/etc/svr/svr.env"));
  EXPECT_THAT(conffiles.output, HasSubstr("/etc/svr/fastdds/two_hosts.xml"));

  const fs::path root = out.root() / "root";
  const CommandResult extract = RunCommand("dpkg-deb -x " + deb.string() + " " + root.string());
  ASSERT_EQ(extract.exit_code, 0) << extract.output;
  // Every conffile is in the package.
  std::stringstream lines(conffiles.output);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    EXPECT_TRUE(fs::is_regular_file(root / line.substr(1))) << line << " listed but not packaged";
  }
  for (const std::string& service : kServices) {
    EXPECT_TRUE(fs::is_regular_file(root / ("usr/bin/svr_" + service))) << service;
  }
  const std::vector<fs::path> units = UnitFiles(root);
  ASSERT_EQ(units.size(), kServices.size() + 3);
  AddSystemBaseTo(root);
  const CommandResult verify = Verify(root, units);
  EXPECT_EQ(verify.exit_code, 0) << verify.output;
  EXPECT_EQ(verify.output, "");
}

/// A datagram socket standing in for systemd's notification socket.
class NotifySocket {
 public:
  explicit NotifySocket(const fs::path& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    path.string().copy(address.sun_path, sizeof(address.sun_path) - 1);
    bound_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0;
    const timeval timeout{0, 100'000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  }
  ~NotifySocket() {
    if (fd_ >= 0) ::close(fd_);
    ::unlink(path_.c_str());
  }
  bool bound() const { return bound_; }
  /// Receives until a message contains @p line or @p timeout passes; all received text.
  bool WaitFor(const std::string& line, std::chrono::seconds timeout, std::string* received) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    char buffer[4096];
    while (std::chrono::steady_clock::now() < deadline) {
      const ssize_t n = ::recv(fd_, buffer, sizeof(buffer), 0);
      if (n <= 0) continue;
      const std::string message(buffer, static_cast<std::size_t>(n));
      *received += message + "\n";
      if (message.find(line) != std::string::npos) return true;
    }
    return false;
  }

 private:
  fs::path path_;
  int fd_ = -1;
  bool bound_ = false;
};

TEST(InstalledService, GatewayIsReadyPingsTheWatchdogAndSaysStopping) {
  UsePrivateDomain();
  const svr::testing::ScratchDir root("", "svr_install_notify");
  InstallInto(root.root());
  if (std::find(kServices.begin(), kServices.end(), "sensor_gateway") == kServices.end()) {
    GTEST_SKIP() << "this build has no sensor gateway (SVR_SERVICES)";
  }
  NotifySocket socket(root.root() / "notify.sock");
  ASSERT_TRUE(socket.bound());
  ::setenv("NOTIFY_SOCKET", (root.root() / "notify.sock").c_str(), 1);
  ::setenv("WATCHDOG_USEC", "1000000", 1);  // 1 s: a ping at least every 0.5 s
  ChildProcess gateway({(root.root() / "usr/bin/svr_sensor_gateway").string(), "-c",
                        kSrc + "/deploy/config/sensor_gateway.yaml", "--log-level", "warn"});
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  std::string received;
  EXPECT_TRUE(socket.WaitFor("READY=1", std::chrono::seconds(60), &received)) << received;
  // Two pings prove they repeat (the sim holds for its first command meanwhile: no driver).
  EXPECT_TRUE(socket.WaitFor("WATCHDOG=1", std::chrono::seconds(5), &received)) << received;
  EXPECT_TRUE(socket.WaitFor("WATCHDOG=1", std::chrono::seconds(5), &received)) << received;
  ::kill(gateway.pid(), SIGTERM);
  EXPECT_TRUE(socket.WaitFor("STOPPING=1", std::chrono::seconds(10), &received)) << received;
  EXPECT_EQ(gateway.Wait(std::chrono::seconds(20)), 0);
}

}  // namespace
}  // namespace svr::testing
