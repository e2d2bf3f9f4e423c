// A scratch folder for one test, shared by the test suites that write files.
#pragma once

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <system_error>

namespace svr::testing {

/// A fresh folder "<prefix><tag>_<pid>_<n>" under the temp folder, created empty and removed
/// with its contents on scope exit. The pid and a counter keep parallel tests apart.
class ScratchDir {
 public:
  ScratchDir(const std::string& prefix, const std::string& tag) {
    static std::atomic<int> counter{0};
    root_ = std::filesystem::temp_directory_path() /
            (prefix + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(root_);
    std::filesystem::create_directories(root_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(root_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  /// root/name: does not exist yet.
  std::string Path(const std::string& name) const { return (root_ / name).string(); }
  const std::filesystem::path& root() const { return root_; }

 private:
  std::filesystem::path root_;
};

}  // namespace svr::testing
