#pragma once

// Orderly shutdown on SIGINT / SIGTERM without doing work in a signal handler.

#include <signal.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace svr {

/// Turns SIGINT and SIGTERM into a flag that threads can poll or wait on.
///
/// Construct exactly one, in main(), before any other thread is started: the constructor
/// blocks SIGINT and SIGTERM in the calling thread, every thread created afterwards
/// inherits that mask, and a watcher thread receives the signals with sigwait(). Threads
/// started earlier still have the signals unblocked and would get the default action
/// (termination); this cannot be checked.
///
/// Only process-directed signals are seen (kill(1), Ctrl-C, systemd, `kill(getpid(), s)`).
/// A signal sent to one thread, e.g. raise() in a multi-threaded program, stays pending
/// on that thread, which has it blocked; use Request() for an in-process stop.
class ShutdownSignal {
 public:
  /// Blocks SIGINT and SIGTERM in the calling thread and starts the watcher thread.
  /// @throws std::logic_error if another ShutdownSignal exists.
  /// @throws std::system_error if the mask cannot be changed or the thread cannot start.
  ShutdownSignal();

  /// Stops the watcher, discards SIGINT/SIGTERM still pending for the process and
  /// restores the signal mask of the calling thread.
  /// Precondition: called on the thread that constructed it (as in main()).
  ~ShutdownSignal();

  ShutdownSignal(const ShutdownSignal&) = delete;
  ShutdownSignal& operator=(const ShutdownSignal&) = delete;
  ShutdownSignal(ShutdownSignal&&) = delete;
  ShutdownSignal& operator=(ShutdownSignal&&) = delete;

  /// True once a signal arrived or Request() was called.
  bool Requested() const;

  /// Blocks until shutdown is requested.
  void Wait() const;

  /// Blocks until shutdown is requested or `timeout` passes; returns Requested().
  bool WaitFor(std::chrono::milliseconds timeout) const;

  /// Requests shutdown from the program itself (e.g. a replay reached its end).
  void Request();

  /// The signal that requested shutdown (SIGINT or SIGTERM); 0 if none did, or if
  /// Request() came first. Later signals do not change it.
  int SignalNumber() const;

 private:
  void Watch();
  void RequestWith(int signal_number);

  sigset_t signals_;        // SIGINT, SIGTERM
  sigset_t previous_mask_;  // of the constructing thread, restored by the destructor
  mutable std::mutex mutex_;
  mutable std::condition_variable requested_cv_;
  bool requested_ = false;  // guarded by mutex_
  int signal_number_ = 0;   // guarded by mutex_
  std::atomic<bool> stopping_{false};
  std::thread watcher_;
};

/// A service's main loop: runs @p run(stop) on a worker thread; when a signal (or Request())
/// asks for shutdown, sets `stop` and joins it. If @p run returns or throws first, shutdown is
/// requested as well, and what it threw is rethrown here after the join. Under systemd
/// (NOTIFY_SOCKET set) it also reports READY=1 when @p run starts, WATCHDOG=1 at half of
/// WATCHDOG_USEC while it runs, and STOPPING=1 on shutdown (svr/base/systemd_notify.h).
void RunUntilShutdown(ShutdownSignal& shutdown, const std::function<void(const std::atomic<bool>& stop)>& run);

}  // namespace svr
