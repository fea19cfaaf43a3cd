#pragma once
// The scaling boundary between float/double and the fixed-point type: tests,
// configuration (gains computed in double, then converted once) and telemetry.
// Not for the fixed-point step functions: on a soft-float target every call
// here is a library call.
//
// to fixed: round to nearest, ties away from zero; out of range (incl. +-inf)
//           saturates and counts `saturated`; NaN gives 0 and counts `nan_input`.
// from fixed: exact to double (raw 2^-F); to float correctly rounded (one
//             rounding, from the exact double).
#include <cstdint>

#include "fuelpump/core/fixed/fixed.hpp"

namespace fuelpump::core::fixed {

namespace detail {
// 2^n as a double, exact for 0 <= n <= 62.
constexpr double pow2(int n) { return static_cast<double>(std::uint64_t{1} << n); }
}  // namespace detail

template <int F>
constexpr Fixed<F> from_double(double x, SatCounter& c) {
  if (x != x) {
    detail::bump(c.nan_input);
    return Fixed<F>::zero();
  }
  const double scaled = x * detail::pow2(F);  // exact: a power of two, and no underflow for F >= 0
  // values that round beyond the range (ties away: 2^31 - 1/2 rounds to 2^31)
  if (scaled >= 2147483647.5) {
    detail::bump(c.saturated);
    return Fixed<F>::max();
  }
  if (scaled <= -2147483648.5) {
    detail::bump(c.saturated);
    return Fixed<F>::min();
  }
  // truncate, then round on the exact remainder (no "x + 0.5", which rounds
  // 0.49999999999999994 up to 1)
  std::int64_t t = static_cast<std::int64_t>(scaled);
  const double frac = scaled - static_cast<double>(t);  // exact (Sterbenz)
  if (frac >= 0.5) {
    ++t;
  } else if (frac <= -0.5) {
    --t;
  }
  return Fixed<F>::from_raw(static_cast<std::int32_t>(t));  // within int32 by the checks above
}

template <int F>
constexpr Fixed<F> from_float(float x, SatCounter& c) {
  return from_double<F>(static_cast<double>(x), c);
}

template <int F>
constexpr double to_double(Fixed<F> x) {
  return static_cast<double>(x.raw()) / detail::pow2(F);
}

template <int F>
constexpr float to_float(Fixed<F> x) {
  return static_cast<float>(to_double(x));
}

}  // namespace fuelpump::core::fixed
