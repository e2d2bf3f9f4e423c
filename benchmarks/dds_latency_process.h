// The subscriber side of the DDS benchmark runs in a second process: this executable,
// re-executed from /proc/self/exe, talking to the parent over two pipes.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace svr::bench {

/// True when the program should stop waiting (e.g. a shutdown signal arrived).
using InterruptCheck = std::function<bool()>;

/// Thrown when an InterruptCheck said stop.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads newline-terminated lines from a file descriptor with a deadline.
class LineReader {
 public:
  enum class Status { kLine, kEndOfFile, kTimeout };

  explicit LineReader(int fd) : fd_(fd) {}

  /// The next line (without its newline) into @p line, waiting at most @p timeout.
  /// @throws Interrupted if @p interrupted returns true (checked every 100 ms).
  /// @throws std::system_error on a read error.
  Status Read(std::string& line, std::chrono::milliseconds timeout, const InterruptCheck& interrupted);

 private:
  int fd_;
  std::string buffer_;  // bytes read but not yet returned
};

/// A child process running this executable with @p args. Its stdin is a command pipe
/// (SendLine), its file descriptor 3 a result pipe (ReadLine), its stdout and stderr go to
/// our stderr; it starts with no blocked signals and default SIGPIPE, and gets SIGTERM if
/// the parent dies.
///
/// Stopping it (destructor, errors) closes its stdin so that it can delete its DDS entities
/// and shared-memory segments itself, and sends SIGKILL only if it has not exited within
/// 2 s. The destructor reaps it: no error path leaves a process behind.
class ChildProcess {
 public:
  /// The child's end of the result pipe.
  static constexpr int kResultFd = 3;

  /// @param args the arguments after argv[0].
  /// @param interrupted consulted while waiting for the child.
  /// @throws std::system_error if the pipes or fork fail.
  ChildProcess(const std::vector<std::string>& args, InterruptCheck interrupted);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// Writes @p line and a newline to the child's stdin.
  /// @throws std::runtime_error if the child is gone (message has its exit status).
  void SendLine(const std::string& line);

  /// The next line (without newline) the child wrote to its result pipe.
  /// @param waiting_for what the line is, for the error message ("the latency result").
  /// @throws std::runtime_error if @p timeout passes or the child exits first (the child is
  ///         then stopped; the message has its exit status). Interrupted if interrupted.
  std::string ReadLine(std::chrono::milliseconds timeout, const std::string& waiting_for);

  /// Closes the child's stdin and waits up to @p timeout for it to exit, killing it after that.
  /// @throws std::runtime_error unless it exited with status 0 in time.
  void Wait(std::chrono::milliseconds timeout);

  pid_t pid() const { return pid_; }

 private:
  /// Reaps the child if it has exited within @p timeout; true if it is gone.
  bool Reap(std::chrono::milliseconds timeout);
  /// Closes stdin, waits up to 2 s, then SIGKILL; reaps.
  void Stop();
  /// "exited with status 1", "was killed by signal 9 (Killed)", "is still running".
  std::string DescribeStatus() const;

  pid_t pid_ = -1;
  int command_fd_ = -1;  // write end of the child's stdin
  int result_fd_ = -1;   // read end of the child's fd 3
  LineReader results_{-1};
  InterruptCheck interrupted_;
  bool reaped_ = false;
  bool killed_ = false;  // we sent SIGKILL
  int status_ = 0;       // waitpid status once reaped_
};

/// Writes @p line and a newline to file descriptor @p fd (the child side of the result pipe).
/// @throws std::system_error on a write error.
void WriteLineToFd(int fd, const std::string& line);

}  // namespace svr::bench
