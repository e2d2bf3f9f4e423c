// A test that hangs is reported by ctest as a bare "Timeout" with the output of a killed
// process, which says neither where nor why. HangWatchdog turns a hang into a failure that
// names the phase the test was in and, where gdb is installed, prints every thread's stack.
#pragma once

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>

namespace svr::testing {

class HangWatchdog {
 public:
  /// Aborts the test process if it is still alive after @p limit (choose it below the ctest
  /// timeout, so this report comes first).
  explicit HangWatchdog(std::chrono::seconds limit) : limit_(limit) {
    thread_ = std::thread([this] { Watch(); });
  }
  ~HangWatchdog() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  HangWatchdog(const HangWatchdog&) = delete;
  HangWatchdog& operator=(const HangWatchdog&) = delete;

  /// Names what the test does now; printed at once (unbuffered) and in the hang report.
  void Phase(const std::string& phase) {
    std::lock_guard<std::mutex> lock(mutex_);
    phase_ = phase;
    std::cerr << "[phase] " << phase << std::endl;
  }

 private:
  void Watch() {
    std::unique_lock<std::mutex> lock(mutex_);
    if (wake_.wait_for(lock, limit_, [this] { return done_; })) return;
    std::cerr << "HANG: still running after " << limit_.count() << " s, in phase: " << phase_ << std::endl;
    const std::string command = "command -v gdb >/dev/null && gdb -p " + std::to_string(::getpid()) +
                                " -batch -ex 'thread apply all bt' 1>&2 2>/dev/null || echo '(gdb not installed: no stacks)' 1>&2";
    if (std::system(command.c_str()) != 0) std::cerr << "(gdb could not attach)" << std::endl;
    std::abort();
  }

  const std::chrono::seconds limit_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::string phase_ = "start";
  std::thread thread_;
};

}  // namespace svr::testing
