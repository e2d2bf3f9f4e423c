// Two "hosts" on one machine for integration_two_hosts_test: network namespaces `robot` and
// `workstation` joined by a veth pair, link impairment (tc netem, or a user-space stand-in
// where the kernel lacks netem), and the program that runs a process inside a namespace.
#pragma once

#include <fcntl.h>
#include <linux/if.h>
#include <linux/if_tun.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <memory>
#include <sstream>
#include <cerrno>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "test_process.h"

namespace svr::testing {

/// `ip`'s absolute path (ChildProcess execs without a PATH search); empty if missing.
inline std::string IpCommand() {
  const CommandResult which = RunCommand("command -v ip");
  std::string path = which.output.substr(0, which.output.find('\n'));
  return which.exit_code == 0 ? path : "";
}

/// Deletes namespaces `svr-robot-<pid>` / `svr-ws-<pid>` left behind by test processes that
/// died without cleaning up (SIGKILL, a crash): their pid no longer exists.
inline void RemoveStaleNamespaces() {
  const CommandResult list = RunCommand("ip netns list");
  std::istringstream lines(list.output);
  for (std::string line; std::getline(lines, line);) {
    const std::string name = line.substr(0, line.find(' '));
    for (const std::string prefix : {"svr-robot-", "svr-ws-"}) {
      if (name.rfind(prefix, 0) != 0) continue;
      const std::string pid = name.substr(prefix.size());
      if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
      if (::kill(std::stoi(pid), 0) != 0 && errno == ESRCH) RunCommand("ip netns del " + name);
    }
  }
}

/// A user-space stand-in for `tc netem delay D loss L` on a point-to-point link: two TAP
/// devices whose frames a thread copies across, each after D and dropped with probability L;
/// optionally dropping multicast frames, as networks without multicast do (broadcast, i.e.
/// ARP, still passes). Used where the kernel has no netem qdisc (CONFIG_NET_SCH_NETEM unset),
/// and for a network without multicast (no nftables tool needed).
class ImpairedTapLink {
 public:
  /// Creates TAP devices @p a and @p b in the calling thread's network namespace.
  /// @throws std::runtime_error naming the device if one cannot be created.
  ImpairedTapLink(const std::string& a, const std::string& b, std::chrono::microseconds delay, double loss,
                  bool drop_multicast)
      : delay_(delay), loss_(loss), drop_multicast_(drop_multicast), random_(static_cast<unsigned>(::getpid())) {
    fds_[0] = Open(a);
    fds_[1] = Open(b);
    thread_ = std::thread([this] { Forward(); });
  }
  ~ImpairedTapLink() {
    done_ = true;
    thread_.join();
    for (int fd : fds_) ::close(fd);
  }
  ImpairedTapLink(const ImpairedTapLink&) = delete;
  ImpairedTapLink& operator=(const ImpairedTapLink&) = delete;

  std::uint64_t forwarded() const { return forwarded_; }
  std::uint64_t dropped() const { return dropped_; }

 private:
  struct Frame {
    std::chrono::steady_clock::time_point due;
    int to = 0;
    std::vector<char> bytes;
  };

  static int Open(const std::string& name) {
    const int fd = ::open("/dev/net/tun", O_RDWR | O_CLOEXEC | O_NONBLOCK);
    ifreq request{};
    request.ifr_flags = IFF_TAP | IFF_NO_PI;
    name.copy(request.ifr_name, IFNAMSIZ - 1);
    if (fd < 0 || ::ioctl(fd, TUNSETIFF, &request) != 0) {
      if (fd >= 0) ::close(fd);
      throw std::runtime_error("cannot create TAP device " + name + " (/dev/net/tun)");
    }
    return fd;
  }

  // Ethernet destination with the group bit set, but not broadcast ff:ff:ff:ff:ff:ff.
  static bool IsMulticast(const char* frame, ssize_t n) {
    if (n < 6 || (frame[0] & 1) == 0) return false;
    for (int i = 0; i < 6; ++i) {
      if (static_cast<unsigned char>(frame[i]) != 0xff) return true;
    }
    return false;
  }

  void Forward() {
    std::deque<Frame> queue;  // due times are monotone: one constant delay
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    std::vector<char> buffer(65536);
    while (!done_) {
      const auto now = std::chrono::steady_clock::now();
      while (!queue.empty() && queue.front().due <= now) {
        // A device that is down refuses the write: the frame is lost, as on a cut cable.
        if (::write(fds_[queue.front().to], queue.front().bytes.data(), queue.front().bytes.size()) > 0) ++forwarded_;
        queue.pop_front();
      }
      int timeout_ms = 5;
      if (!queue.empty()) {
        const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(queue.front().due - now).count();
        timeout_ms = static_cast<int>(std::max<long long>(0, std::min<long long>(wait, 5)));
      }
      pollfd polls[2] = {{fds_[0], POLLIN, 0}, {fds_[1], POLLIN, 0}};
      if (::poll(polls, 2, timeout_ms) <= 0) continue;
      for (int side = 0; side < 2; ++side) {
        if ((polls[side].revents & POLLIN) == 0) continue;
        for (int burst = 0; burst < 256; ++burst) {
          const ssize_t n = ::read(fds_[side], buffer.data(), buffer.size());
          if (n <= 0) break;
          if (uniform(random_) < loss_ || (drop_multicast_ && IsMulticast(buffer.data(), n))) {
            ++dropped_;
            continue;
          }
          queue.push_back({std::chrono::steady_clock::now() + delay_, 1 - side,
                           std::vector<char>(buffer.begin(), buffer.begin() + n)});
        }
      }
    }
  }

  std::chrono::microseconds delay_;
  double loss_;
  bool drop_multicast_;
  std::mt19937 random_;
  int fds_[2] = {-1, -1};
  std::atomic<bool> done_{false};
  std::atomic<std::uint64_t> forwarded_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::thread thread_;
};

/// Two network namespaces, robot (10.77.0.1) and workstation (10.77.0.2), joined by one
/// link: a veth pair, or with a user-space impairment the TAP pair above. Unique names with
/// the pid; the destructor deletes both namespaces (and with them the link).
class TwoNamespaces {
 public:
  struct Impairment {
    std::chrono::milliseconds delay{0};
    double loss = 0;              // probability per frame, each direction
    bool drop_multicast = false;  // user-space link only
  };

  /// Whether this process may create network namespaces; @p why says what failed if not.
  static bool Permitted(std::string* why) {
    const std::string probe = "svr-probe-" + std::to_string(::getpid());
    const CommandResult add = RunCommand("ip netns add " + probe);
    RunCommand("ip netns del " + probe);
    *why = add.output;
    return add.exit_code == 0;
  }

  /// Whether the kernel has the netem qdisc (tried on the loopback of a scratch namespace).
  static bool KernelHasNetem() {
    const std::string probe = "svr-probe-" + std::to_string(::getpid());
    RunCommand("ip netns add " + probe);
    const CommandResult netem = RunCommand("tc -n " + probe + " qdisc add dev lo root netem delay 1ms");
    RunCommand("ip netns del " + probe);
    return netem.exit_code == 0;
  }

  /// @param user_space_impairment build the TAP link with this impairment instead of veth.
  /// @throws std::runtime_error with the failing command and its output.
  explicit TwoNamespaces(const Impairment* user_space_impairment = nullptr) {
    const std::string pid = std::to_string(::getpid());
    robot_ = "svr-robot-" + pid;
    workstation_ = "svr-ws-" + pid;
    robot_link_ = "svrr" + pid;
    workstation_link_ = "svrw" + pid;
    Run("ip netns add " + robot_);
    Run("ip netns add " + workstation_);
    if (user_space_impairment != nullptr) {
      tap_link_ = std::make_unique<ImpairedTapLink>(robot_link_, workstation_link_, user_space_impairment->delay,
                                                    user_space_impairment->loss, user_space_impairment->drop_multicast);
    } else {
      Run("ip link add " + robot_link_ + " type veth peer name " + workstation_link_);
    }
    Run("ip link set " + robot_link_ + " netns " + robot_);
    Run("ip link set " + workstation_link_ + " netns " + workstation_);
    Run("ip -n " + robot_ + " addr add 10.77.0.1/24 dev " + robot_link_);
    Run("ip -n " + workstation_ + " addr add 10.77.0.2/24 dev " + workstation_link_);
    for (const std::string& ns : {robot_, workstation_}) Run("ip -n " + ns + " link set lo up");
    SetLink(true);
  }
  ~TwoNamespaces() {
    LeaveRobot();
    // Anything still running in our namespaces was started by this test (e.g. a tool's own
    // child that outlived its parent): end it before the namespaces go.
    for (const std::string& ns : {robot_, workstation_}) RunCommand("ip netns pids " + ns + " | xargs -r kill -KILL");
    tap_link_.reset();  // closing a TAP's descriptor deletes the device
    RunCommand("ip netns del " + robot_);
    RunCommand("ip netns del " + workstation_);
  }
  TwoNamespaces(const TwoNamespaces&) = delete;
  TwoNamespaces& operator=(const TwoNamespaces&) = delete;

  const std::string& robot() const { return robot_; }
  const std::string& workstation() const { return workstation_; }
  const std::string& robot_link() const { return robot_link_; }
  const std::string& workstation_link() const { return workstation_link_; }
  const ImpairedTapLink* tap_link() const { return tap_link_.get(); }

  /// Brings the link up (with a multicast route, which the kernel removes with the link; Fast
  /// DDS picks the interface itself, a host without a default route may need it) or down
  /// (ip link set down on the robot's side: a cut cable).
  void SetLink(bool up) {
    if (up) {
      Run("ip -n " + robot_ + " link set " + robot_link_ + " up");
      Run("ip -n " + workstation_ + " link set " + workstation_link_ + " up");
      RunCommand("ip -n " + robot_ + " route replace 224.0.0.0/4 dev " + robot_link_);
      RunCommand("ip -n " + workstation_ + " route replace 224.0.0.0/4 dev " + workstation_link_);
    } else {
      Run("ip -n " + robot_ + " link set " + robot_link_ + " down");
    }
  }

  /// tc netem on both ends: @p delay and @p loss in each direction.
  void AddNetem(const Impairment& impairment) {
    const std::string spec = " root netem delay " + std::to_string(impairment.delay.count()) + "ms loss " +
                             std::to_string(impairment.loss * 100) + "%";
    Run("tc -n " + robot_ + " qdisc add dev " + robot_link_ + spec);
    Run("tc -n " + workstation_ + " qdisc add dev " + workstation_link_ + spec);
  }

  /// Bytes received by the workstation's end of the link so far.
  std::uint64_t WorkstationRxBytes() const {
    const CommandResult stats = RunCommand("ip netns exec " + workstation_ + " cat /sys/class/net/" +
                                           workstation_link_ + "/statistics/rx_bytes");
    return stats.exit_code == 0 ? std::stoull(stats.output) : 0;
  }

  /// Moves the calling thread into the robot's namespace; what it creates from then on (DDS
  /// participants and their threads) lives there. Restored by LeaveRobot().
  void EnterRobot() {
    original_ = ::open("/proc/self/ns/net", O_RDONLY | O_CLOEXEC);
    const int fd = ::open(("/var/run/netns/" + robot_).c_str(), O_RDONLY | O_CLOEXEC);
    const bool entered = fd >= 0 && ::setns(fd, CLONE_NEWNET) == 0;
    if (fd >= 0) ::close(fd);
    if (!entered) throw std::runtime_error("cannot enter network namespace " + robot_);
  }
  void LeaveRobot() {
    if (original_ < 0) return;
    ::setns(original_, CLONE_NEWNET);
    ::close(original_);
    original_ = -1;
  }

  /// argv that runs @p args inside namespace @p ns.
  std::vector<std::string> In(const std::string& ns, std::vector<std::string> args) const {
    std::vector<std::string> argv = {ip_, "netns", "exec", ns};
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
  }

 private:
  static void Run(const std::string& command) {
    const CommandResult result = RunCommand(command);
    if (result.exit_code != 0) throw std::runtime_error("`" + command + "` failed: " + result.output);
  }

  std::string ip_ = IpCommand();
  std::string robot_, workstation_, robot_link_, workstation_link_;
  std::unique_ptr<ImpairedTapLink> tap_link_;
  int original_ = -1;
};

}  // namespace svr::testing
