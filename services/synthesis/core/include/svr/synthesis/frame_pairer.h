#pragma once

// Approximate-time pairing of real camera frames with the virtual frames rendered for the same
// instant (issue 7, step 1). The virtual world renders the twin's view of each real instant a
// little later than the real frame arrives, so both streams are buffered and each real frame is
// paired with the virtual frame whose stamp is nearest to it, if that is within
// PairingConfig::max_offset_s. A frame that cannot be paired is dropped and counted; it is
// never composited with a stale partner.
//
// Each stream must arrive in stamp order (DDS keeps the order of one writer). A real frame is
// decided as soon as a virtual frame stamped at or after it has arrived: later virtual frames
// can only be farther from it. Until then it waits, at most max_pending frames deep.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace svr::synthesis {

struct PairingConfig {
  /// s, >= 0: largest |t_real - t_virtual| of a pair. Half a camera period (10 Hz) by default.
  double max_offset_s = 0.05;
  /// >= 1: frames of one stream waiting for a partner; the oldest is dropped beyond it.
  std::size_t max_pending = 8;

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// Running counts of a pairer.
struct PairingCounts {
  std::uint64_t paired = 0;
  std::uint64_t unpaired_real = 0;     ///< real frames dropped without a partner
  std::uint64_t unpaired_virtual = 0;  ///< virtual frames dropped without a partner
  std::uint64_t out_of_order = 0;      ///< frames older than the last of their stream, dropped
};

template <typename RealFrame, typename VirtualFrame>
class ApproximateTimePairer {
 public:
  struct Pair {
    double real_stamp_s = 0;
    double virtual_stamp_s = 0;
    RealFrame real;
    VirtualFrame virtual_frame;
  };

  /// @throws std::invalid_argument if config.Validate() does.
  explicit ApproximateTimePairer(PairingConfig config) : config_(config) { config_.Validate(); }

  /// Adds a real frame; returns the pairs this completes (oldest first).
  /// @throws std::invalid_argument for a non-finite stamp.
  std::vector<Pair> AddReal(double stamp_s, RealFrame frame) {
    if (Accept(stamp_s, last_real_s_, "real")) real_.emplace_back(stamp_s, std::move(frame));
    return Drain();
  }

  /// Adds a virtual frame; returns the pairs this completes (oldest first).
  /// @throws std::invalid_argument for a non-finite stamp.
  std::vector<Pair> AddVirtual(double stamp_s, VirtualFrame frame) {
    if (Accept(stamp_s, last_virtual_s_, "virtual")) {
      virtual_.emplace_back(stamp_s, std::move(frame));
    }
    return Drain();
  }

  const PairingCounts& counts() const { return counts_; }
  std::size_t pending_real() const { return real_.size(); }
  std::size_t pending_virtual() const { return virtual_.size(); }

 private:
  bool Accept(double stamp_s, double& last_s, const char* stream) {
    if (!std::isfinite(stamp_s)) {
      throw std::invalid_argument(std::string("ApproximateTimePairer: ") + stream +
                                  " frame stamp must be finite, got " + std::to_string(stamp_s));
    }
    if (stamp_s < last_s) {
      ++counts_.out_of_order;
      return false;
    }
    last_s = stamp_s;
    return true;
  }

  std::vector<Pair> Drain() {
    std::vector<Pair> pairs;
    while (virtual_.size() > config_.max_pending) DropVirtual();
    while (!real_.empty()) {
      const double t_real = real_.front().first;
      // Virtual frames too old for this real frame are too old for every later one as well.
      while (!virtual_.empty() && virtual_.front().first < t_real - config_.max_offset_s) {
        DropVirtual();
      }
      const bool decided = !virtual_.empty() && virtual_.back().first >= t_real;
      if (!decided) {
        if (real_.size() <= config_.max_pending) break;
        // Forced: too many real frames are waiting; decide on what has arrived.
      }
      std::size_t best = virtual_.size();
      double best_offset = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < virtual_.size(); ++i) {
        const double offset = std::abs(virtual_[i].first - t_real);
        if (offset < best_offset) {
          best_offset = offset;
          best = i;
        }
      }
      if (best < virtual_.size() && best_offset <= config_.max_offset_s) {
        // Older virtual frames are farther from every later real frame than this one.
        for (std::size_t i = 0; i < best; ++i) DropVirtual();
        pairs.push_back(Pair{t_real, virtual_.front().first, std::move(real_.front().second),
                             std::move(virtual_.front().second)});
        virtual_.pop_front();
        ++counts_.paired;
      } else {
        ++counts_.unpaired_real;
      }
      real_.pop_front();
    }
    return pairs;
  }

  void DropVirtual() {
    virtual_.pop_front();
    ++counts_.unpaired_virtual;
  }

  PairingConfig config_;
  std::deque<std::pair<double, RealFrame>> real_;
  std::deque<std::pair<double, VirtualFrame>> virtual_;
  double last_real_s_ = -std::numeric_limits<double>::infinity();
  double last_virtual_s_ = -std::numeric_limits<double>::infinity();
  PairingCounts counts_;
};

}  // namespace svr::synthesis
