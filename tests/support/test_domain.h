// Test helpers shared by the DDS tests.
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <thread>

namespace svr::testing {

/// Puts this test process on a private DDS domain (SVR_DOMAIN_ID in [100, 230]) so that
/// parallel ctest runs and other SVR processes on the machine do not see each other.
/// Child processes started afterwards inherit it.
inline int UsePrivateDomain() {
  std::seed_seq seed{static_cast<unsigned>(::getpid()),
                     static_cast<unsigned>(std::chrono::steady_clock::now().time_since_epoch().count())};
  std::mt19937 random(seed);
  const int domain = 100 + static_cast<int>(random() % 131);
  ::setenv("SVR_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  ::unsetenv("ROS_DOMAIN_ID");
  return domain;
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
