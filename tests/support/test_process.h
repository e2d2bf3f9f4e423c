// Running the project's programs from tests, as a user would from a shell.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace svr::testing {

struct CommandResult {
  int exit_code = -1;  ///< -1 if the command died of a signal
  std::string output;  ///< stdout and stderr, interleaved
};

/// Runs @p command through the shell and waits for it.
inline CommandResult RunCommand(const std::string& command) {
  CommandResult result;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

/// A program started with fork/exec; stopped with SIGTERM (then SIGKILL) if still running at
/// the end of the test, so it gets the chance to release its shared memory.
class ChildProcess {
 public:
  explicit ChildProcess(std::vector<std::string> args) {
    pid_ = ::fork();
    if (pid_ == 0) {
      std::vector<char*> argv;
      for (auto& arg : args) argv.push_back(arg.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
  }
  ~ChildProcess() {
    if (pid_ > 0 && !exited_ && StopWith(SIGTERM) == -1 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// Sends @p signal and returns the exit code, or -1 if it died of a signal or hung.
  int StopWith(int signal, std::chrono::seconds timeout = std::chrono::seconds(10)) {
    if (!exited_) ::kill(pid_, signal);  // a reaped pid may already be another process's
    return Wait(timeout);
  }
  pid_t pid() const { return pid_; }

  /// Whether it has exited, without waiting; @p status receives the wait status if so.
  bool HasExited(int* status = nullptr) {
    int raw = 0;
    if (!exited_ && ::waitpid(pid_, &raw, WNOHANG) == pid_) {
      exited_ = true;
      status_ = raw;
    }
    if (exited_ && status != nullptr) *status = status_;
    return exited_;
  }

  /// Waits for the exit; the exit code, or -1 on a signal or a timeout.

  int Wait(std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      if (HasExited(&status)) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = 0;
};

/// Writes a Fast DDS participant profile "svr_participant" with UDPv4 only to @p path and
/// returns the path. A child started with FASTRTPS_DEFAULT_PROFILES_FILE set to it and then
/// SIGKILLed leaves no shared-memory segments behind (integration_cli_test counts those as
/// leaks), and talks to the others as a process on another host would.
inline std::string WriteUdpOnlyProfile(const std::string& path) {
  std::ofstream(path) << R"(<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles>
  <transport_descriptors><transport_descriptor><transport_id>udp</transport_id><type>UDPv4</type>
  </transport_descriptor></transport_descriptors>
  <participant profile_name="svr_participant"><rtps><userTransports><transport_id>udp</transport_id>
  </userTransports><useBuiltinTransports>false</useBuiltinTransports></rtps></participant>
</profiles></dds>)";
  return path;
}

}  // namespace svr::testing
