// Test helpers shared by the DDS tests.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <thread>

namespace svr::testing {

/// Puts this test process on a private DDS domain (SVR_DOMAIN_ID in [100, 230]) so that
/// parallel ctest runs and other SVR processes on the machine do not see each other.
/// Child processes started afterwards inherit it. The domain is reserved for the life of
/// the process with a lock file in /tmp, so two tests running at the same time never draw
/// the same one (a random draw alone collides often: 131 domains, dozens of DDS tests).
inline int UsePrivateDomain() {
  std::seed_seq seed{static_cast<unsigned>(::getpid()),
                     static_cast<unsigned>(std::chrono::steady_clock::now().time_since_epoch().count())};
  std::mt19937 random(seed);
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const int domain = 100 + static_cast<int>(random() % 131);
    const std::string lock_path = "/tmp/svr_test_domain_" + std::to_string(domain) + ".lock";
    const int fd = ::open(lock_path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd);
      continue;
    }
    // The descriptor stays open (and the lock held) until the process exits.
    ::setenv("SVR_DOMAIN_ID", std::to_string(domain).c_str(), 1);
    ::unsetenv("ROS_DOMAIN_ID");
    return domain;
  }
  std::fprintf(stderr, "UsePrivateDomain: every test domain is reserved by another process\n");
  std::abort();
}

/// Polls @p condition every 10 ms until it holds or @p timeout passes; returns whether it held.
inline bool WaitUntil(const std::function<bool()>& condition,
                      std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace svr::testing
