#pragma once
// Events of the fixed-point arithmetic, counted per stage: the caller owns one
// SatCounter per stage (a member of the observer, of the current loop, ...) and
// passes it to every operation of that stage, so the simulator can report each
// stage's count and a nominal run can assert zero. No globals, no heap.
#include <cstdint>

namespace fuelpump::core::fixed {

struct SatCounter {
  std::uint32_t saturated = 0;    // a result clipped to its format's range (incl. -min, |min|, +-inf in)
  std::uint32_t div_by_zero = 0;  // x / 0: result max or min by the sign of x, 0 for 0 / 0
  std::uint32_t nan_input = 0;    // NaN at the float boundary: result 0
  std::uint32_t domain = 0;       // sqrt of a negative: result 0

  constexpr void reset() { *this = SatCounter{}; }
  // Saturating sum: a wrapped counter would read as "clean".
  constexpr std::uint32_t total() const {
    std::uint64_t sum = std::uint64_t{saturated} + div_by_zero + nan_input + domain;
    return sum > UINT32_MAX ? UINT32_MAX : static_cast<std::uint32_t>(sum);
  }
  constexpr bool clean() const { return total() == 0U; }
};

namespace detail {
// Counters stop at the maximum instead of wrapping back to zero.
constexpr void bump(std::uint32_t& n) {
  if (n != UINT32_MAX) ++n;
}
}  // namespace detail

}  // namespace fuelpump::core::fixed
