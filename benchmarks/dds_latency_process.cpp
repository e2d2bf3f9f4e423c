#include "dds_latency_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <system_error>
#include <thread>

namespace svr::bench {

namespace {

constexpr std::chrono::milliseconds kReapPoll{5};
constexpr std::chrono::milliseconds kInterruptPoll{100};
// A child whose stdin was closed gets this long to delete its entities and exit.
constexpr std::chrono::milliseconds kStopGrace{2000};

std::system_error SystemError(const std::string& what) {
  return std::system_error(errno, std::generic_category(), what);
}

void CloseFd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

std::string Seconds(std::chrono::milliseconds duration) {
  char text[32];
  std::snprintf(text, sizeof text, "%g s", static_cast<double>(duration.count()) / 1000.0);
  return text;
}

}  // namespace

LineReader::Status LineReader::Read(std::string& line, std::chrono::milliseconds timeout,
                                    const InterruptCheck& interrupted) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    const std::size_t newline = buffer_.find('\n');
    if (newline != std::string::npos) {
      line = buffer_.substr(0, newline);
      buffer_.erase(0, newline + 1);
      return Status::kLine;
    }
    if (interrupted && interrupted()) throw Interrupted("interrupted");
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return Status::kTimeout;
    pollfd poll_fd{fd_, POLLIN, 0};
    const int ready = ::poll(&poll_fd, 1, static_cast<int>(std::min(left, kInterruptPoll).count()));
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) throw SystemError("poll on a benchmark pipe");
    if (ready == 0) continue;
    char chunk[4096];
    const ssize_t got = ::read(fd_, chunk, sizeof chunk);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw SystemError("read from a benchmark pipe");
    if (got == 0) return Status::kEndOfFile;
    buffer_.append(chunk, static_cast<std::size_t>(got));
  }
}

ChildProcess::ChildProcess(const std::vector<std::string>& args, InterruptCheck interrupted)
    : interrupted_(std::move(interrupted)) {
  int command_pipe[2];
  int result_pipe[2];
  if (::pipe2(command_pipe, O_CLOEXEC) != 0) throw SystemError("pipe2 for the subscriber's commands");
  if (::pipe2(result_pipe, O_CLOEXEC) != 0) {
    const std::system_error error = SystemError("pipe2 for the subscriber's results");
    ::close(command_pipe[0]);
    ::close(command_pipe[1]);
    throw error;
  }
  // Everything the child needs is prepared before fork: between fork and exec only
  // async-signal-safe calls are allowed (the parent has Fast DDS threads).
  std::vector<std::string> argv_strings;
  argv_strings.emplace_back("svr_bench_dds");
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& arg : argv_strings) argv.push_back(arg.data());
  argv.push_back(nullptr);
  sigset_t no_signals;
  sigemptyset(&no_signals);
  const pid_t parent = ::getpid();

  pid_ = ::fork();
  if (pid_ < 0) {
    const std::system_error error = SystemError("fork of the subscriber process");
    for (int fd : {command_pipe[0], command_pipe[1], result_pipe[0], result_pipe[1]}) ::close(fd);
    throw error;
  }
  if (pid_ == 0) {
    // Child. stdout -> stderr, so Fast DDS or library output cannot reach the parent's table.
    if (::dup2(command_pipe[0], STDIN_FILENO) < 0 || ::dup2(STDERR_FILENO, STDOUT_FILENO) < 0) ::_exit(127);
    if (result_pipe[1] == kResultFd) {
      if (::fcntl(kResultFd, F_SETFD, 0) != 0) ::_exit(127);  // dup2 onto itself keeps O_CLOEXEC
    } else if (::dup2(result_pipe[1], kResultFd) < 0) {
      ::_exit(127);
    }
    ::close_range(kResultFd + 1, ~0U, 0);  // no inherited sockets or segments of the parent's participants
    // The mask and ignored dispositions survive exec: undo the parent's (ShutdownSignal, SIGPIPE).
    ::signal(SIGPIPE, SIG_DFL);
    ::sigprocmask(SIG_SETMASK, &no_signals, nullptr);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);  // the parent died before prctl
    ::execv("/proc/self/exe", argv.data());
    ::_exit(127);
  }
  ::close(command_pipe[0]);
  ::close(result_pipe[1]);
  command_fd_ = command_pipe[1];
  result_fd_ = result_pipe[0];
  results_ = LineReader(result_fd_);
}

ChildProcess::~ChildProcess() {
  Stop();
  CloseFd(result_fd_);
}

void ChildProcess::SendLine(const std::string& line) {
  const std::string data = line + "\n";
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t written = command_fd_ < 0 ? -1 : ::write(command_fd_, data.data() + done, data.size() - done);
    if (written < 0 && errno == EINTR) continue;
    if (written < 0) {
      const std::string cause = command_fd_ < 0 ? "its stdin is closed" : std::strerror(errno);
      Stop();
      throw std::runtime_error("cannot send '" + line + "' to the subscriber process (pid " + std::to_string(pid_) +
                               "): " + cause + "; it " + DescribeStatus());
    }
    done += static_cast<std::size_t>(written);
  }
}

std::string ChildProcess::ReadLine(std::chrono::milliseconds timeout, const std::string& waiting_for) {
  std::string line;
  switch (results_.Read(line, timeout, interrupted_)) {
    case LineReader::Status::kLine:
      return line;
    case LineReader::Status::kTimeout:
      Stop();
      throw std::runtime_error("the subscriber process (pid " + std::to_string(pid_) + ") did not send " +
                               waiting_for + " within " + Seconds(timeout) + "; it " + DescribeStatus());
    case LineReader::Status::kEndOfFile:
      break;
  }
  // The child closed fd 3: it exited or crashed.
  Stop();
  throw std::runtime_error("the subscriber process (pid " + std::to_string(pid_) + ") " + DescribeStatus() +
                           " before it sent " + waiting_for + " (its messages, if any, are above on stderr)");
}

void ChildProcess::Wait(std::chrono::milliseconds timeout) {
  CloseFd(command_fd_);  // EOF on its stdin: a child that missed "quit" exits too
  if (!Reap(timeout)) {
    Stop();
    throw std::runtime_error("the subscriber process (pid " + std::to_string(pid_) + ") did not exit within " +
                             Seconds(timeout) + "; it " + DescribeStatus());
  }
  if (!WIFEXITED(status_) || WEXITSTATUS(status_) != 0) {
    throw std::runtime_error("the subscriber process (pid " + std::to_string(pid_) + ") " + DescribeStatus());
  }
}

bool ChildProcess::Reap(std::chrono::milliseconds timeout) {
  if (reaped_ || pid_ <= 0) return true;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    const pid_t done = ::waitpid(pid_, &status_, WNOHANG);
    if (done == pid_) {
      reaped_ = true;
      return true;
    }
    if (done < 0 && errno != EINTR) {  // not our child any more: nothing to reap
      reaped_ = true;
      status_ = 0;
      return true;
    }
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(kReapPoll);
  }
}

void ChildProcess::Stop() {
  CloseFd(command_fd_);
  if (Reap(kStopGrace)) return;
  ::kill(pid_, SIGKILL);
  killed_ = true;
  while (::waitpid(pid_, &status_, 0) < 0 && errno == EINTR) {
  }
  reaped_ = true;
}

std::string ChildProcess::DescribeStatus() const {
  if (!reaped_) return "is still running";
  if (WIFEXITED(status_)) return "exited with status " + std::to_string(WEXITSTATUS(status_));
  if (WIFSIGNALED(status_)) {
    const int signal_number = WTERMSIG(status_);
    const std::string how = killed_ ? "did not exit within 2 s of its stdin closing and was killed"
                                    : "was killed by signal " + std::to_string(signal_number) + " (" +
                                          ::strsignal(signal_number) + ")";
    return how + "; its shared-memory files may remain in /dev/shm (`fastdds shm clean` removes them)";
  }
  return "ended with wait status " + std::to_string(status_);
}

void WriteLineToFd(int fd, const std::string& line) {
  const std::string data = line + "\n";
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t written = ::write(fd, data.data() + done, data.size() - done);
    if (written < 0 && errno == EINTR) continue;
    if (written < 0) throw SystemError("write to the benchmark's result pipe");
    done += static_cast<std::size_t>(written);
  }
}

}  // namespace svr::bench
