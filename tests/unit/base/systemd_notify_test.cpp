// sd_notify readiness, watchdog and stopping messages as systemd receives them: the test
// binds the datagram socket systemd would and points NOTIFY_SOCKET at it.
#include "svr/base/systemd_notify.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "svr/base/shutdown.h"

namespace svr {
namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;

/// A bound AF_UNIX datagram socket named by NOTIFY_SOCKET for the test's lifetime, read on
/// its own thread as systemd does: the queue of a unix datagram socket is short
/// (net.unix.max_dgram_qlen) and a full one blocks the sender.
class FakeServiceManager {
 public:
  FakeServiceManager() {
    path_ = ::testing::TempDir() + "/svr_notify_" + std::to_string(::getpid()) + ".sock";
    ::unlink(path_.c_str());
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    if (fd_ < 0 || path_.size() >= sizeof(address.sun_path)) return;
    path_.copy(address.sun_path, path_.size());
    bound_ = ::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0;
    if (!bound_) return;
    ::setenv("NOTIFY_SOCKET", path_.c_str(), 1);
    const timeval poll_period{0, 20'000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &poll_period, sizeof(poll_period));
    reader_ = std::thread([this] {
      char buffer[4096];
      while (!done_) {
        const ssize_t n = ::recv(fd_, buffer, sizeof(buffer), 0);
        if (n <= 0) continue;
        std::lock_guard<std::mutex> lock(mutex_);
        messages_.emplace_back(buffer, static_cast<std::size_t>(n));
      }
    });
  }
  ~FakeServiceManager() {
    done_ = true;
    if (reader_.joinable()) reader_.join();
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
    ::unsetenv("WATCHDOG_PID");
    if (fd_ >= 0) ::close(fd_);
    ::unlink(path_.c_str());
  }
  bool bound() const { return bound_; }

  /// Every datagram received so far, oldest first (waits briefly for ones in flight).
  std::vector<std::string> Messages() {
    std::this_thread::sleep_for(100ms);
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_;
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
  std::atomic<bool> done_{false};
  std::mutex mutex_;
  std::vector<std::string> messages_;
  std::thread reader_;
};

int Count(const std::vector<std::string>& messages, const std::string& line) {
  int n = 0;
  for (const std::string& message : messages) n += message.find(line) != std::string::npos ? 1 : 0;
  return n;
}

TEST(SystemdNotify, WithoutNotifySocketEverythingIsANoOp) {
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  EXPECT_FALSE(systemd::Ready());
  EXPECT_FALSE(systemd::WatchdogPing());
  EXPECT_FALSE(systemd::Stopping());
  EXPECT_FALSE(systemd::WatchdogTimeout().has_value());
}

TEST(SystemdNotify, EachCallSendsItsStateLine) {
  FakeServiceManager manager;
  ASSERT_TRUE(manager.bound());
  EXPECT_TRUE(systemd::Ready("listening"));
  EXPECT_TRUE(systemd::WatchdogPing());
  EXPECT_TRUE(systemd::Stopping());
  const std::vector<std::string> messages = manager.Messages();
  ASSERT_EQ(messages.size(), 3U);
  EXPECT_THAT(messages[0], HasSubstr("READY=1"));
  EXPECT_THAT(messages[0], HasSubstr("STATUS=listening"));
  EXPECT_EQ(messages[1], "WATCHDOG=1");
  EXPECT_THAT(messages[2], HasSubstr("STOPPING=1"));
}

TEST(SystemdNotify, WatchdogTimeoutIsOnlyForTheProcessItNames) {
  FakeServiceManager manager;
  ::setenv("WATCHDOG_USEC", "2000000", 1);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  ASSERT_TRUE(systemd::WatchdogTimeout().has_value());
  EXPECT_EQ(*systemd::WatchdogTimeout(), 2s);
  // A child that inherited the variables from its service must not ping for it.
  ::setenv("WATCHDOG_PID", std::to_string(::getpid() + 1).c_str(), 1);
  EXPECT_FALSE(systemd::WatchdogTimeout().has_value());
}

TEST(SystemdNotify, RunUntilShutdownIsReadyThenPingsAtHalfTheWatchdogThenStops) {
  // First, so that every thread after it (the manager's too) has SIGTERM blocked.
  ShutdownSignal shutdown;
  FakeServiceManager manager;
  ASSERT_TRUE(manager.bound());
  ::setenv("WATCHDOG_USEC", "100000", 1);  // 100 ms: pings every 50 ms
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  std::atomic<bool> stopped_by_flag{false};
  // The service "runs" until the signal comes, 600 ms later: 12 ping periods.
  std::thread terminator([] {
    std::this_thread::sleep_for(600ms);
    ::kill(::getpid(), SIGTERM);
  });
  RunUntilShutdown(shutdown, [&](const std::atomic<bool>& stop) {
    while (!stop) std::this_thread::sleep_for(5ms);
    stopped_by_flag = true;
  });
  terminator.join();
  EXPECT_TRUE(stopped_by_flag);
  const std::vector<std::string> messages = manager.Messages();
  ASSERT_GE(messages.size(), 3U);
  EXPECT_THAT(messages.front(), HasSubstr("READY=1"));
  EXPECT_THAT(messages.back(), HasSubstr("STOPPING=1"));
  EXPECT_EQ(Count(messages, "READY=1"), 1);
  EXPECT_EQ(Count(messages, "STOPPING=1"), 1);
  // 600 ms at one ping per 50 ms is about 12; a loaded machine may stretch the periods, but
  // fewer than 4 would mean the pings are not at half the timeout (at the full timeout
  // there would be 6 at most, and systemd would kill the service between two of them).
  EXPECT_GE(Count(messages, "WATCHDOG=1"), 4);
  EXPECT_LE(Count(messages, "WATCHDOG=1"), 14);
}

TEST(SystemdNotify, RunUntilShutdownSendsNoPingsWithoutAWatchdog) {
  ShutdownSignal shutdown;
  FakeServiceManager manager;
  ASSERT_TRUE(manager.bound());
  RunUntilShutdown(shutdown, [](const std::atomic<bool>&) { std::this_thread::sleep_for(100ms); });
  const std::vector<std::string> messages = manager.Messages();
  ASSERT_EQ(messages.size(), 2U);
  EXPECT_THAT(messages[0], HasSubstr("READY=1"));
  EXPECT_THAT(messages[1], HasSubstr("STOPPING=1"));
}

}  // namespace
}  // namespace svr
