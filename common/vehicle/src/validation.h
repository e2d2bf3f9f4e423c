#pragma once

// Always-on input checks shared by the Validate() methods and the model entry points. Each
// throws std::invalid_argument with a complete sentence: "<where>.<field> must be ... (got v)".

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace svr::vehicle::detail {

inline std::string FormatValue(double value) {
  std::ostringstream os;
  os.precision(10);
  os << value;
  return os.str();
}

[[noreturn]] inline void ThrowField(const char* where, const char* field, const std::string& rule,
                                    double value) {
  throw std::invalid_argument(std::string(where) + "." + field + " must be " + rule + " (got " +
                              FormatValue(value) + ")");
}

inline void RequireFinite(const char* where, const char* field, double value) {
  if (!std::isfinite(value)) ThrowField(where, field, "finite", value);
}

inline void RequirePositive(const char* where, const char* field, double value) {
  if (!(std::isfinite(value) && value > 0)) ThrowField(where, field, "finite and > 0", value);
}

inline void RequireNonNegative(const char* where, const char* field, double value) {
  if (!(std::isfinite(value) && value >= 0)) ThrowField(where, field, "finite and >= 0", value);
}

/// value in the interval from lo to hi, each end open or closed. NaN always fails.
inline void RequireInRange(const char* where, const char* field, double value, double lo,
                           double hi, bool lo_closed, bool hi_closed) {
  const bool above = lo_closed ? value >= lo : value > lo;
  const bool below = hi_closed ? value <= hi : value < hi;
  if (!(std::isfinite(value) && above && below)) {
    ThrowField(where, field,
               std::string("in ") + (lo_closed ? "[" : "(") + FormatValue(lo) + ", " +
                   FormatValue(hi) + (hi_closed ? "]" : ")"),
               value);
  }
}

}  // namespace svr::vehicle::detail
