#pragma once

// The fallback of a per-frame estimate (issue 7: "on failure it falls back to the previous
// good transform or to none, and says which"): the last accepted model of a stream while it is
// at most max_age frames old, else the identity (no registration). The registration's errors
// are colocation errors, correlated from frame to frame, so a recent model is a good guess.

#include <stdexcept>
#include <string>

namespace svr::synthesis {

/// Where the model used for a frame came from.
enum class TransformSource {
  kEstimated,          ///< this frame's estimate passed the checks
  kPreviousTransform,  ///< fallback: the last accepted one (within the age limit)
  kIdentity,           ///< fallback: none (no recent good estimate)
  kNotRequested,       ///< matcher "none": identity by choice, not a fallback
};
std::string ToString(TransformSource source);
/// True for the fallbacks (kPreviousTransform, kIdentity): this frame's estimate was not used
/// although one was asked for.
bool IsFallback(TransformSource source);

template <typename Model>
class FallbackTracker {
 public:
  struct Decision {
    Model model;
    TransformSource source;
  };

  /// @p identity: the model of "no registration".
  /// @throws std::invalid_argument if @p max_age_frames < 0.
  FallbackTracker(int max_age_frames, Model identity)
      : max_age_(max_age_frames), identity_(identity), previous_(identity) {
    if (max_age_frames < 0) {
      throw std::invalid_argument("FallbackTracker: max_fallback_age_frames must be >= 0, got " +
                                  std::to_string(max_age_frames));
    }
  }

  /// The model for this frame given its estimate and whether the estimate was accepted.
  Decision Update(bool accepted, const Model& estimate) {
    if (accepted) {
      has_previous_ = true;
      previous_age_ = 0;
      previous_ = estimate;
      return {estimate, TransformSource::kEstimated};
    }
    if (has_previous_ && previous_age_ < max_age_) {
      ++previous_age_;
      return {previous_, TransformSource::kPreviousTransform};
    }
    has_previous_ = false;
    return {identity_, TransformSource::kIdentity};
  }

  /// Forgets the last accepted model (a new sequence, a relocalisation).
  void Reset() {
    has_previous_ = false;
    previous_age_ = 0;
    previous_ = identity_;
  }

 private:
  int max_age_;
  Model identity_;
  bool has_previous_ = false;
  int previous_age_ = 0;
  Model previous_;
};

}  // namespace svr::synthesis
