#pragma once

// The synthesis worker's next pair. The matcher may be slower than the camera: a pair that a
// newer one supersedes before the worker takes it is only counted (the node's skipped_busy),
// never composited late. Not thread-safe (the node guards it with its mutex).

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

namespace svr::synthesis {

template <typename T>
class NewestSlot {
 public:
  /// Keeps the last of @p items, if there is one.
  /// @returns how many items it supersedes: the others of @p items and the one held before.
  std::uint64_t Offer(std::vector<T> items) {
    if (items.empty()) return 0;
    const std::uint64_t superseded = items.size() - 1 + (item_ ? 1 : 0);
    item_ = std::move(items.back());
    return superseded;
  }

  /// The item held, once; nullopt if none.
  std::optional<T> Take() {
    std::optional<T> item = std::move(item_);
    item_.reset();
    return item;
  }

  bool has_value() const { return item_.has_value(); }

 private:
  std::optional<T> item_;
};

}  // namespace svr::synthesis
