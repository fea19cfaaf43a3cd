#pragma once
// The one arithmetic layer of the control core. Every step function reaches
// sin, cos, sqrt and the constants through here, so that a fixed-point scalar
// can be swapped in later by overloading these few functions, and so that no
// libm call (whose results differ between glibc and newlib) enters the core.
#include <cstdint>
#include <type_traits>

namespace fuelpump::core {

template <typename T>
struct Const {
  static constexpr T pi = T(3.14159265358979323846);
  static constexpr T two_pi = T(6.28318530717958647692);
  static constexpr T half_pi = T(1.57079632679489661923);
  static constexpr T inv_two_pi = T(0.159154943091895335769);
  static constexpr T sqrt3 = T(1.73205080756887729353);
  static constexpr T inv_sqrt3 = T(0.577350269189625764509);
};

template <typename T>
constexpr T clamp(T x, T lo, T hi) {
  return x < lo ? lo : (x > hi ? hi : x);
}

template <typename T>
constexpr T abs_of(T x) {
  return x < T(0) ? -x : x;
}

template <typename T>
constexpr T sign_of(T x) {
  return x > T(0) ? T(1) : (x < T(0) ? T(-1) : T(0));
}

// Saturation used as the boundary-layer replacement of sgn(s).
template <typename T>
constexpr T sat(T x) {
  return clamp(x, T(-1), T(1));
}

// IEEE-754 square root: one instruction (VSQRT.F32 / SQRTSS), correctly
// rounded on both host and Cortex-M4F, so results agree bit for bit.
inline float sqrt_of(float x) { return __builtin_sqrtf(x); }
inline double sqrt_of(double x) { return __builtin_sqrt(x); }

// Round half away from zero, without libm. Saturates at the int32 range and
// gives 0 for NaN: a float-to-int conversion out of range is undefined
// behaviour, and no input may reach it.
// One compare on the common path: |x| < T(2147483647) (for float that is 2^31) is
// inside the int32 range after the half added or taken, and goes straight to the
// conversion; NaN, infinities and the rest take the full checks (the same result
// for every input as the checks in that order alone). __builtin_fabs is no libm
// call (VABS on the M4F, a sign-bit clear in soft float). On the M4F this saves
// some 40 instructions a PASMC step (round_to_int runs in every wrap and sin_cos).
template <typename T>
constexpr std::int32_t round_to_int(T x) {
  T a{};
  if constexpr (std::is_same_v<T, float>) {
    a = __builtin_fabsf(x);
  } else {
    a = static_cast<T>(__builtin_fabs(static_cast<double>(x)));
  }
  if (!(a < T(2147483647.0))) {
    if (!(x == x)) return 0;
    if (x >= T(2147483647.0)) return INT32_MAX;
    if (x <= T(-2147483648.0)) return INT32_MIN;
  }
  return static_cast<std::int32_t>(x >= T(0) ? x + T(0.5) : x - T(0.5));
}

// Wrap to [-pi, pi).
template <typename T>
constexpr T wrap_pi(T x) {
  const std::int32_t k = round_to_int(x * Const<T>::inv_two_pi);
  T r = x - static_cast<T>(k) * Const<T>::two_pi;
  if (r >= Const<T>::pi) r -= Const<T>::two_pi;
  if (r < -Const<T>::pi) r += Const<T>::two_pi;
  return r;
}

// Wrap to [0, 2 pi).
template <typename T>
constexpr T wrap_two_pi(T x) {
  T r = wrap_pi(x);
  if (r < T(0)) r += Const<T>::two_pi;
  return r;
}

template <typename T>
struct SinCos {
  T s;
  T c;
};

// sin and cos together: quadrant reduction with a two-constant Cody-Waite
// split of pi/2, then Taylor polynomials on [-pi/4, pi/4] (error < 2e-7 there,
// below float's half ulp of 1). Fixed work: no loops, no branches on data
// except the quadrant select.
template <typename T>
constexpr SinCos<T> sin_cos(T x) {
  constexpr T two_over_pi = T(0.636619772367581343076);
  constexpr T pio2_hi = T(1.5703125);                  // exact in 8 bits
  constexpr T pio2_lo = T(4.83826794896619231321e-4);  // pi/2 - pio2_hi
  const std::int32_t q = round_to_int(x * two_over_pi);
  const T qf = static_cast<T>(q);
  const T r = (x - qf * pio2_hi) - qf * pio2_lo;
  const T r2 = r * r;
  const T sr = r * (T(1) + r2 * (T(-1.0 / 6.0) + r2 * (T(1.0 / 120.0) + r2 * (T(-1.0 / 5040.0)))));
  const T cr = T(1) + r2 * (T(-0.5) + r2 * (T(1.0 / 24.0) + r2 * (T(-1.0 / 720.0) + r2 * T(1.0 / 40320.0))));
  switch (static_cast<std::uint32_t>(q) & 3U) {
    case 0U: return {sr, cr};
    case 1U: return {cr, -sr};
    case 2U: return {-sr, -cr};
    default: return {-cr, sr};
  }
}

}  // namespace fuelpump::core

namespace fuelpump::core {

// exp(x) for configuration-time constants (filter and observer poles), never
// called in a step function: scaling and squaring of a Taylor series, so the
// host and the target compute the same bits.
template <typename T>
constexpr T exp_of(T x) {
  int halvings = 0;
  while (abs_of(x) > T(0.125)) {
    x *= T(0.5);
    ++halvings;
  }
  T term = T(1);
  T sum = T(1);
  for (int n = 1; n <= 10; ++n) {
    term *= x / static_cast<T>(n);
    sum += term;
  }
  for (int i = 0; i < halvings; ++i) sum *= sum;
  return sum;
}

// Circle limit of a d-q voltage with d-axis priority (keeps the field-weakening
// current); returns true when the demand was cut.
template <typename T>
constexpr bool limit_dq(T& ud_V, T& uq_V, T vmax_V) {
  bool limited = false;
  if (abs_of(ud_V) > vmax_V) {
    ud_V = sign_of(ud_V) * vmax_V;
    limited = true;
  }
  const T room = vmax_V * vmax_V - ud_V * ud_V;
  const T uq_max = room > T(0) ? sqrt_of(room) : T(0);
  if (abs_of(uq_V) > uq_max) {
    uq_V = sign_of(uq_V) * uq_max;
    limited = true;
  }
  return limited;
}

}  // namespace fuelpump::core
