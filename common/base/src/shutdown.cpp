#include "svr/base/shutdown.h"

#include "svr/base/systemd_notify.h"

#include <exception>

#include <pthread.h>

#include <algorithm>
#include <cerrno>
#include <ctime>
#include <stdexcept>
#include <system_error>

namespace svr {

namespace {

// At most one ShutdownSignal per process: the signal mask is process-wide state.
std::atomic<bool> g_instance_exists{false};

// The signal the destructor sends to the watcher thread to wake it up.
constexpr int kWakeSignal = SIGTERM;

void CheckPthread(int result, const char* what) {
  if (result != 0) {
    throw std::system_error(result, std::generic_category(), what);
  }
}

}  // namespace

ShutdownSignal::ShutdownSignal() {
  if (g_instance_exists.exchange(true)) {
    throw std::logic_error("ShutdownSignal: an instance already exists; create one in main()");
  }
  try {
    sigemptyset(&signals_);
    sigaddset(&signals_, SIGINT);
    sigaddset(&signals_, SIGTERM);
    CheckPthread(pthread_sigmask(SIG_BLOCK, &signals_, &previous_mask_),
                 "ShutdownSignal: pthread_sigmask");
    try {
      watcher_ = std::thread([this] { Watch(); });
    } catch (...) {
      pthread_sigmask(SIG_SETMASK, &previous_mask_, nullptr);
      throw;
    }
  } catch (...) {
    g_instance_exists = false;
    throw;
  }
}

ShutdownSignal::~ShutdownSignal() {
  stopping_ = true;
  // Directed at the watcher, which has the signal blocked: it stays pending until its
  // sigwait() takes it, so the wake-up cannot be lost.
  pthread_kill(watcher_.native_handle(), kWakeSignal);
  watcher_.join();
  // Signals that reached the process after the watcher stopped would take their default
  // action (termination) once unblocked; the program is shutting down anyway.
  const timespec no_wait{0, 0};
  while (sigtimedwait(&signals_, nullptr, &no_wait) > 0) {
  }
  pthread_sigmask(SIG_SETMASK, &previous_mask_, nullptr);
  g_instance_exists = false;
}

bool ShutdownSignal::Requested() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return requested_;
}

void ShutdownSignal::Wait() const {
  std::unique_lock<std::mutex> lock(mutex_);
  requested_cv_.wait(lock, [this] { return requested_; });
}

bool ShutdownSignal::WaitFor(std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return requested_cv_.wait_for(lock, timeout, [this] { return requested_; });
}

void ShutdownSignal::Request() { RequestWith(0); }

int ShutdownSignal::SignalNumber() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return signal_number_;
}

void ShutdownSignal::RequestWith(int signal_number) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (requested_) {
      return;
    }
    requested_ = true;
    signal_number_ = signal_number;
  }
  requested_cv_.notify_all();
}

void ShutdownSignal::Watch() {
  for (;;) {
    int signal_number = 0;
    if (sigwait(&signals_, &signal_number) != 0) {
      continue;  // only EINVAL is possible, and the set is valid
    }
    if (stopping_) {
      return;
    }
    RequestWith(signal_number);
  }
}

void RunUntilShutdown(ShutdownSignal& shutdown, const std::function<void(const std::atomic<bool>& stop)>& run) {
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  std::thread worker([&] {
    try {
      run(stop);
    } catch (...) {
      failure = std::current_exception();
    }
    shutdown.Request();
  });
  // Under systemd (Type=notify): the node is built before this call, so running means ready.
  // Watchdog pings come from this waiting thread at half the unit's WatchdogSec.
  systemd::Ready();
  if (const auto timeout = systemd::WatchdogTimeout()) {
    const auto period = std::max(std::chrono::milliseconds(1),
                                 std::chrono::duration_cast<std::chrono::milliseconds>(*timeout / 2));
    do {
      systemd::WatchdogPing();
    } while (!shutdown.WaitFor(period));
  } else {
    shutdown.Wait();
  }
  systemd::Stopping();
  stop = true;
  worker.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace svr
