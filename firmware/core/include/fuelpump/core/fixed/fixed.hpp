#pragma once
// Signed fixed point Q(31-F).F: value = raw * 2^-F, raw an int32.
//
// Why int32 storage with int64 intermediates: int32 is the register width of
// the Cortex-M3/M4 (one register per value, single-cycle ALU ops), and the
// M3's SMULL gives the whole 32x32->64 product in one instruction, so a
// product is exact before its one rounding and every operation below is
// correctly rounded (an error of at most 1/2 LSB of the result, or exact).
// int16 storage (ST MCSDK) would give 3e-5 relative resolution, too coarse for
// integrators; int64 storage would double every load, store and add.
//
// F may be 0..62 (F > 31 is a pure fraction, |x| < 2^(31-F)), so each signal
// can keep its SI unit with a format of its own (docs/fixed_point.md):
// k_gam2 = 1e-9 in Q59 has 9.5 significant digits.
//
// Rules, every operation, every input (docs/fixed_point.md):
// - rounding to nearest everywhere, error <= 1/2 LSB: products, sums and shifts
//   (mul, rescale, the accumulators' results) round ties up, floor(x + 1/2), as
//   a DSP's rounding multiply does (ARM SMMULR, IQmath's _IQmpy): two
//   instructions on the M3 (ADDS, ADC) where ties away cost five (issue 10's
//   sixth round, docs/fixed_point.md); division and the conversion from double
//   round ties away from zero (as core::round_to_int does);
// - results outside the format saturate to its max / min and count one event
//   in the caller's SatCounter; nothing wraps;
// - x / 0 gives max / min by the sign of x (0 for 0 / 0) and counts div_by_zero;
// - no undefined behaviour: shifts only on non-negative values (unsigned
//   magnitudes, or floor_shift's x and ~x) and only by less than the width, no
//   signed overflow (sums that can leave the range go through
//   __builtin_add_overflow / __builtin_sub_overflow, GCC and Clang), no INT_MIN / -1;
// - no float, no libm: the integer ops build for a Cortex-M3 with soft-float
//   without a single __aeabi_f* / __aeabi_d* call. 64-bit division
//   (__aeabi_uldivmod) is used by div() only, and only when the shifted
//   numerator or the denominator exceed 32 bits.
#include <cstdint>

#include "fuelpump/core/fixed/sat_counter.hpp"

namespace fuelpump::core::fixed {

template <int F>
class Fixed {
  static_assert(F >= 0 && F <= 62, "fractional bits F must be within 0..62");

 public:
  static constexpr int kFracBits = F;

  constexpr Fixed() = default;
  static constexpr Fixed from_raw(std::int32_t raw) {
    Fixed x;
    x.raw_ = raw;
    return x;
  }
  constexpr std::int32_t raw() const { return raw_; }

  static constexpr Fixed zero() { return from_raw(0); }
  static constexpr Fixed lsb() { return from_raw(1); }
  static constexpr Fixed max() { return from_raw(INT32_MAX); }
  static constexpr Fixed min() { return from_raw(INT32_MIN); }

  friend constexpr bool operator==(Fixed a, Fixed b) { return a.raw_ == b.raw_; }
  friend constexpr bool operator!=(Fixed a, Fixed b) { return a.raw_ != b.raw_; }
  friend constexpr bool operator<(Fixed a, Fixed b) { return a.raw_ < b.raw_; }
  friend constexpr bool operator<=(Fixed a, Fixed b) { return a.raw_ <= b.raw_; }
  friend constexpr bool operator>(Fixed a, Fixed b) { return a.raw_ > b.raw_; }
  friend constexpr bool operator>=(Fixed a, Fixed b) { return a.raw_ >= b.raw_; }

 private:
  std::int32_t raw_ = 0;
};

namespace detail {

inline constexpr std::uint64_t kTwo31 = std::uint64_t{1} << 31;

// The value unchanged, hidden from the optimiser (no instruction): on the Cortex-M an
// empty asm with the operand in a register; elsewhere plain. Why: where GCC knows that an
// int64 value fits int32 (a saturated result, a clamp), it drops the truncation and
// sign extension, keeps the int64, and then multiplies 64 x 64 (MUL, MLA, UMULL and an
// add: 3 to 4 instructions more than one SMULL) in the step's products.
inline std::int32_t opaque_i32(std::int32_t x) {
#if defined(__arm__)
  __asm__("" : "+r"(x));
#endif
  return x;
}

// The exact product of two int32 (|p| <= 2^62): one SMULL on the Cortex-M3/M4.
// Same value on every target; constant evaluation takes the plain product.
constexpr std::int64_t product(std::int32_t a, std::int32_t b) {
  if (!__builtin_is_constant_evaluated()) {
    a = opaque_i32(a);
    b = opaque_i32(b);
  }
  return std::int64_t{a} * b;
}

// |x| without overflow, also for INT64_MIN.
constexpr std::uint64_t magnitude(std::int64_t x) {
  return x < 0 ? std::uint64_t{0} - static_cast<std::uint64_t>(x) : static_cast<std::uint64_t>(x);
}

// The int32 of sign and magnitude, saturated (and counted) when out of range.
constexpr std::int32_t from_sign_magnitude(bool negative, std::uint64_t mag, SatCounter& c) {
  if (negative) {
    if (mag > kTwo31) {
      bump(c.saturated);
      return INT32_MIN;
    }
    return mag == kTwo31 ? INT32_MIN : -static_cast<std::int32_t>(mag);
  }
  if (mag > kTwo31 - 1U) {
    bump(c.saturated);
    return INT32_MAX;
  }
  return static_cast<std::int32_t>(mag);
}

// True when x is an int32 value: x + 2^31 in [0, 2^32), in unsigned arithmetic
// (one add with carry and a test of the high word on the M3).
constexpr bool fits_int32(std::int64_t x) {
  return ((static_cast<std::uint64_t>(x) + 0x80000000U) >> 32) == 0U;
}

constexpr std::int32_t saturate(std::int64_t x, SatCounter& c) {
  if (fits_int32(x)) return static_cast<std::int32_t>(x);
  bump(c.saturated);
  return x < 0 ? INT32_MIN : INT32_MAX;
}

// floor(x 2^-D) for any int64 x, 0 < D < 64, by shifts of non-negative values only
// (~x >= 0 for x < 0): GCC and Clang make it one arithmetic shift.
template <int D>
constexpr std::int64_t floor_shift(std::int64_t x) {
  static_assert(D > 0 && D < 64, "floor_shift: 0 < D < 64");
  return x >= 0 ? (x >> D) : ~(~x >> D);
}

// round(mag * 2^-d) for d >= 1, ties away from zero; any uint64 mag (magnitudes:
// ties away and ties up agree for them). floor + the first dropped bit: no
// "mag + half" that could overflow.
constexpr std::uint64_t round_down_shift(std::uint64_t mag, int d) {
  if (d < 64) return (mag >> d) + ((mag >> (d - 1)) & 1U);
  if (d == 64) return mag >> 63;  // value < 1; exactly 1/2 (mag = 2^63) rounds up to 1
  return 0;                       // value < 1/2
}

// floor(x 2^-d) for any int64 x, 0 < d < 64 (floor_shift<D> below, with d at run time).
constexpr std::int64_t floor_shift_rt(std::int64_t x, int d) { return x >= 0 ? (x >> d) : ~(~x >> d); }

// x * 2^-d rounded to nearest, ties up, floor(x 2^-d + 1/2), without saturation; any
// int64 x, d >= 1. In two's complement x = q 2^d + r, 0 <= r < 2^d, and adding 2^(d-1)
// carries into q exactly when r's top bit (x's bit d - 1) is set: floor + that bit, no add
// that could overflow. |result| <= 2^62 for d = 1. d >= 64: |x 2^-d| <= 1/2, and the one
// value -1/2 (x = INT64_MIN, d = 64) rounds up to 0, so 0.
constexpr std::int64_t round_shift_i64(std::int64_t x, int d) {
  if (d >= 64) return 0;
  return floor_shift_rt(x, d) + static_cast<std::int64_t>((static_cast<std::uint64_t>(x) >> (d - 1)) & 1U);
}

// x * 2^-d rounded to nearest (ties up), saturated to int32; any d, any x.
constexpr std::int32_t round_shift(std::int64_t x, int d, SatCounter& c) {
  if (d > 0) return saturate(round_shift_i64(x, d), c);
  const bool negative = x < 0;
  std::uint64_t mag = magnitude(x);
  if (d < 0 && mag != 0U) {
    const int e = -d;
    // mag << e >= 2^32 saturates whatever the sign; otherwise the shift fits.
    if (e >= 32 || (mag >> (32 - e)) != 0U) {
      bump(c.saturated);
      return negative ? INT32_MIN : INT32_MAX;
    }
    mag <<= e;
  }
  return from_sign_magnitude(negative, mag, c);
}

// t 2^-D saturated to int32 for 0 < D < 32, where t already holds the rounding's
// 2^(D-1) (shifted_fits_int32 is the range test): the floor fits int32 exactly when t's high word h (floor(t 2^-32)) lies in
// [-2^(D-1), 2^(D-1)) (the bounds are multiples of 2^32 for D >= 1), that is
// (h + 2^(D-1)) mod 2^32 < 2^D: an add and a shift of the high word, then the low word
// of the 64-bit shift is the result (ADD, LSRS, BNE, LSRS, ORR on the M3). A saturated
// result takes the sign of `negative` (the unrounded value's).
template <int D>
constexpr bool shifted_fits_int32(std::uint64_t t) {
  static_assert(D > 0 && D < 32, "shifted_fits_int32: 0 < D < 32");
  const auto h = static_cast<std::uint32_t>(t >> 32);
  return ((h + (std::uint32_t{1} << (D - 1))) >> D) == 0U;
}
template <int D>
constexpr std::int32_t saturate_shifted(std::uint64_t t, bool negative, SatCounter& c) {
  if (shifted_fits_int32<D>(t)) return static_cast<std::int32_t>(static_cast<std::uint32_t>(t >> D));
  bump(c.saturated);
  return negative ? INT32_MIN : INT32_MAX;
}

// round_shift with the shift known at compile time: the step's form. Same result
// and same count as round_shift(x, D, c) for every x (tests/firmware/test_fixed_arith.cpp
// compares them), in a few 32-bit instructions on the M3 instead of the generic
// shift and range check:
//   ties up: round(x 2^-D) = floor((x + 2^(D-1)) 2^-D);
//   D < 32: t = x + 2^(D-1) in uint64 (modulo 2^64). It wraps only for x within
//   2^(D-1) of INT64_MAX, where the exact result (about 2^(63-D) >= 2^32) saturates:
//   the wrapped t fails the range test too (its high word is near 2^31), and the
//   saturated side is x's sign, so no overflow test is needed;
//   D >= 32: floor + x's bit D - 1 (round_shift_i64's form, no add that could wrap),
//   |result| <= 2^(63-D): for D >= 33 no int64 input can leave int32, no range check at
//   all; D = 32 reaches 2^31 from x >= 2^63 - 2^31: checked.
template <int D>
constexpr std::int32_t round_shift_c(std::int64_t x, SatCounter& c) {
  if constexpr (D <= 0 || D >= 63) {
    return round_shift(x, D, c);
  } else if constexpr (D < 32) {
    constexpr std::uint64_t half = std::uint64_t{1} << (D - 1);
    return saturate_shifted<D>(static_cast<std::uint64_t>(x) + half, x < 0, c);
  } else {
    if constexpr (D >= 33) {
      return static_cast<std::int32_t>(round_shift_i64(x, D));
    } else {
      return saturate(round_shift_i64(x, D), c);
    }
  }
}

// The same for an exact product of two int32 (|p| <= 2^62): p + 2^(D-1) cannot
// overflow for D <= 62, and for D >= 32 the result (|.| <= 2^30 + 1/2) needs no
// range check: for D = 32 it is the high word of p + 2^31 (SMLAL onto 2^31 on the M3).
template <int D>
constexpr std::int32_t round_shift_product(std::int64_t p, SatCounter& c) {
  if constexpr (D <= 0 || D >= 63) {
    return round_shift(p, D, c);
  } else {
    constexpr std::int64_t half = std::int64_t{1} << (D - 1);
    const std::int64_t t = p + half;  // |p| + 2^61 < 2^63
    if constexpr (D >= 32) {
      return static_cast<std::int32_t>(floor_shift<D>(t));
    } else {
      return saturate_shifted<D>(static_cast<std::uint64_t>(t), p < 0, c);
    }
  }
}

// acc + p held within the int64 range [-2^63, 2^63 - 1] (counted when held): one
// 64-bit add and its overflow flag on the M3 (ADDS, ADCS, BVS), nothing else.
// The held range is the whole int64 range: no sum's value is ever negated (the
// accumulators are only rounded, round_shift_c takes any int64, and compared), so
// -2^63 needs no exclusion. (Until issue 10's third round the held range was
// +-(2^63 - 1): a sum of exactly -2^63 was held at -2^63 + 1 and counted, at a cost of
// a 64-bit compare and branch per add, 4 instructions on the M3; both give the same
// rounded result for every shift D >= 1, since the two differ in the lowest bit and
// round_shift_c adds 2^(D-1) - 1 there, which carries in neither.)
constexpr std::int64_t add_held(std::int64_t acc, std::int64_t p, SatCounter& c) {
  std::int64_t r = 0;
  if (__builtin_add_overflow(acc, p, &r)) {
    bump(c.saturated);
    return p > 0 ? INT64_MAX : INT64_MIN;
  }
  return r;
}

// round(n / d), ties away, d >= 1. The 32-bit case is one UDIV on the M3;
// the general case is __aeabi_uldivmod.
constexpr std::uint64_t udiv_round(std::uint64_t n, std::uint64_t d) {
  std::uint64_t q = 0;
  std::uint64_t r = 0;
  if ((n >> 32) == 0U && (d >> 32) == 0U) {
    const auto n32 = static_cast<std::uint32_t>(n);
    const auto d32 = static_cast<std::uint32_t>(d);
    q = n32 / d32;
    r = n32 % d32;
  } else {
    q = n / d;
    r = n % d;
  }
  return q + (r >= d - r ? 1U : 0U);  // 2 r >= d without overflow
}

// round(2^56 / v), ties away, for 1 <= v < 2^31: udiv_round(2^56, v) without the
// 64-bit division (__aeabi_uldivmod, a library loop on the M3) where the quotient
// fits 31 bits, v > 2^25 (the SVPWM's 1/vdc in Q36 above 32 V):
//   s = clz(v) in 1..6, vn = v 2^s in [2^31, 2^32);
//   z = (2^32 - 1) / (floor(vn 2^-16) + 1): one UDIV, z <= 2^48 / vn, below it by
//   a relative 2^-14 at most;
//   q0 = z 2^(8+s) <= q = floor(2^56 / v), q - q0 < 2^31 2^-14 = 2^17;
//   two steps q += floor((2^56 - q v) z 2^(s-48)) (the remainder is >= 0 and
//   < 2^17 v < 2^48, then < 10 v): each leaves q <= its floor and
//   q - q_i < (q - q_{i-1}) 2^-14 + 2, so q - q2 <= 2;
//   two exact steps up, then the rounding on the exact remainder.
// Equal to udiv_round(2^56, v) for every v (test_fixed_arith.cpp); v <= 2^25 (the
// result >= 2^31 saturates anyway) takes udiv_round itself.
constexpr std::uint64_t recip_q56_round(std::uint32_t v) {
  constexpr std::uint64_t kNum = std::uint64_t{1} << 56;
  if (v <= (std::uint32_t{1} << 25) || v >= 0x80000000U) return udiv_round(kNum, v == 0U ? 1U : v);
  const int s = __builtin_clz(v);
  const std::uint32_t vn = v << s;
  const std::uint32_t z = 0xFFFFFFFFU / ((vn >> 16) + 1U);
  auto q = static_cast<std::uint32_t>(std::uint64_t{z} << (8 + s));  // < 2^31
  for (int i = 0; i < 2; ++i) {
    const std::uint64_t rem = kNum - std::uint64_t{q} * v;  // >= 0: q never passes floor
    q += static_cast<std::uint32_t>(((rem >> 16) * z) >> (32 - s));
  }
  std::uint64_t rem = kNum - std::uint64_t{q} * v;
  for (int i = 0; i < 2; ++i) {
    if (rem >= v) {
      ++q;
      rem -= v;
    }
  }
  return std::uint64_t{q} + (rem >= v - rem ? 1U : 0U);  // 2 rem >= v without overflow
}

// round(na * 2^s / nb) for 0 <= na <= 2^31, 1 <= nb <= 2^31 and any s; any
// value above 2^31 stands for "saturates" (it is not the exact quotient).
constexpr std::uint64_t div_round_magnitude(std::uint64_t na, std::uint64_t nb, int s) {
  constexpr std::uint64_t kTooBig = std::uint64_t{1} << 32;
  if (na == 0U) return 0;
  if (s < -32) return 0;  // <= 2^31 / 2^33 = 1/4
  if (s <= 32) {
    std::uint64_t n = na;
    std::uint64_t d = nb;
    if (s >= 0) {
      n <<= s;  // <= 2^63
    } else {
      d <<= -s;  // <= 2^63
    }
    return udiv_round(n, d);
  }
  if (s >= 63) return kTooBig;  // >= 2^(s-31) >= 2^32
  // 32 < s < 63: na 2^s / nb = (q0 + r0 / nb) 2^t with q0, r0 of na 2^32 / nb.
  const int t = s - 32;  // 1..30
  const std::uint64_t n0 = na << 32;
  const std::uint64_t q0 = n0 / nb;
  const std::uint64_t r0 = n0 % nb;
  if (q0 >= (kTooBig >> t)) return kTooBig;
  return (q0 << t) + udiv_round(r0 << t, nb);  // r0 < 2^31: r0 << t < 2^61
}

}  // namespace detail

// ---- add, sub, negation, abs, min, max (same format) ------------------------

template <int F>
constexpr Fixed<F> add(Fixed<F> a, Fixed<F> b, SatCounter& c) {
  // the true sum leaves int32 only when a and b have the same sign: a's sign is the side
  std::int32_t r = 0;
  if (__builtin_add_overflow(a.raw(), b.raw(), &r)) {
    detail::bump(c.saturated);
    return a.raw() < 0 ? Fixed<F>::min() : Fixed<F>::max();
  }
  return Fixed<F>::from_raw(r);
}

template <int F>
constexpr Fixed<F> sub(Fixed<F> a, Fixed<F> b, SatCounter& c) {
  // the true difference leaves int32 only when a and b differ in sign: a's sign is the side
  std::int32_t r = 0;
  if (__builtin_sub_overflow(a.raw(), b.raw(), &r)) {
    detail::bump(c.saturated);
    return a.raw() < 0 ? Fixed<F>::min() : Fixed<F>::max();
  }
  return Fixed<F>::from_raw(r);
}

// -min saturates to max (counted).
template <int F>
constexpr Fixed<F> neg(Fixed<F> a, SatCounter& c) {
  if (a.raw() == INT32_MIN) {
    detail::bump(c.saturated);
    return Fixed<F>::max();
  }
  return Fixed<F>::from_raw(-a.raw());
}

// |min| saturates to max (counted).
template <int F>
constexpr Fixed<F> abs(Fixed<F> a, SatCounter& c) {
  return a.raw() < 0 ? neg(a, c) : a;
}

template <int F>
constexpr Fixed<F> min(Fixed<F> a, Fixed<F> b) {
  return b < a ? b : a;
}

template <int F>
constexpr Fixed<F> max(Fixed<F> a, Fixed<F> b) {
  return a < b ? b : a;
}

template <int F>
constexpr Fixed<F> clamp(Fixed<F> x, Fixed<F> lo, Fixed<F> hi) {
  return x < lo ? lo : (hi < x ? hi : x);
}

// ---- rescale between formats -------------------------------------------------

// Fixed<Fs> -> Fixed<Fd>: to fewer fractional bits rounds (ties up), to more
// is exact unless the value leaves the range (saturates, counted).
template <int Fd, int Fs>
constexpr Fixed<Fd> rescale(Fixed<Fs> x, SatCounter& c) {
  return Fixed<Fd>::from_raw(detail::round_shift_c<Fs - Fd>(x.raw(), c));
}

// ---- multiplication -------------------------------------------------------------

// Fixed<Fa> * Fixed<Fb> -> Fixed<Fr>: the exact 64-bit product (SMULL),
// rounded once. Error <= 1/2 LSB of Fr unless saturated.
template <int Fr, int Fa, int Fb>
constexpr Fixed<Fr> mul(Fixed<Fa> a, Fixed<Fb> b, SatCounter& c) {
  const std::int64_t p = detail::product(a.raw(), b.raw());  // |p| <= 2^62: exact
  return Fixed<Fr>::from_raw(detail::round_shift_product<Fa + Fb - Fr>(p, c));
}

template <int F>
constexpr Fixed<F> mul(Fixed<F> a, Fixed<F> b, SatCounter& c) {
  return mul<F, F, F>(a, b, c);
}

// Sum of products with one rounding at the end (dot products, the preview
// servo's sums, theta + ts omega + ts^2/2 accel): each product Fixed<Fa> *
// Fixed<Fb> with Fa + Fb = Fp is exact in Q(Fp) on 64 bits, so terms of
// different formats add as long as their fractional bits sum to Fp. A partial
// sum beyond the int64 range is held at its end; each add that overflows is counted.
template <int Fp>
class MulAcc {
 public:
  template <int Fa, int Fb>
  constexpr void add(Fixed<Fa> a, Fixed<Fb> b, SatCounter& c) {
    static_assert(Fa + Fb == Fp, "MulAcc<Fp>::add: the product format Fa + Fb must be Fp");
    acc_ = detail::add_held(acc_, detail::product(a.raw(), b.raw()), c);
  }
  template <int Fr>
  constexpr Fixed<Fr> result(SatCounter& c) const {
    return Fixed<Fr>::from_raw(detail::round_shift_c<Fp - Fr>(acc_, c));
  }
  constexpr std::int64_t raw() const { return acc_; }

 private:
  std::int64_t acc_ = 0;
};

// ---- division ---------------------------------------------------------------------

// Fixed<Fa> / Fixed<Fb> -> Fixed<Fr>, correctly rounded (ties away), error
// <= 1/2 LSB unless saturated; never INT_MIN / -1 (magnitudes are divided).
template <int Fr, int Fa, int Fb>
constexpr Fixed<Fr> div(Fixed<Fa> a, Fixed<Fb> b, SatCounter& c) {
  if (b.raw() == 0) {
    detail::bump(c.div_by_zero);
    return a.raw() > 0 ? Fixed<Fr>::max() : (a.raw() < 0 ? Fixed<Fr>::min() : Fixed<Fr>::zero());
  }
  const bool negative = (a.raw() < 0) != (b.raw() < 0);
  const std::uint64_t q = detail::div_round_magnitude(detail::magnitude(a.raw()), detail::magnitude(b.raw()), Fr - Fa + Fb);
  return Fixed<Fr>::from_raw(detail::from_sign_magnitude(negative, q, c));
}

template <int F>
constexpr Fixed<F> div(Fixed<F> a, Fixed<F> b, SatCounter& c) {
  return div<F, F, F>(a, b, c);
}

}  // namespace fuelpump::core::fixed
