#pragma once
// sqrt, the binary angle and sin/cos on the fixed-point type: integer only,
// fixed work per call (no data-dependent loop counts), no libm.
//
//   sqrt_of   correctly rounded (ties cannot occur): error <= 1/2 LSB
//   sin_cos   Q30 result, error <= 2 LSB of Q30 (1.9e-9) at every one of the
//             2^32 angles (analysis in docs/fixed_point.md, test in
//             tests/firmware/test_fixed_trig.cpp)
#include <cstdint>

#include "fuelpump/core/fixed/fixed.hpp"

namespace fuelpump::core::fixed {

namespace detail {

// floor(sqrt(n)) and n - floor^2 of a uint64.
struct IsqrtResult {
  std::uint64_t root;
  std::uint64_t rem;
};

// Digit by digit: always 32 iterations (about 540 instructions on a Cortex-M3).
// The reference of isqrt_floor and the builder of its seed table.
constexpr IsqrtResult isqrt_floor_digits(std::uint64_t n) {
  std::uint64_t root = 0;
  std::uint64_t bit = std::uint64_t{1} << 62;
  for (int i = 0; i < 32; ++i) {
    const std::uint64_t trial = root + bit;
    if (n >= trial) {
      n -= trial;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return {root, n};
}

// floor(sqrt(a)) seeds for a 32-bit a in [idx 2^22, (idx+1) 2^22), idx = 256..1023 (a's
// top 10 bits), at the cell's middle: floor(sqrt(idx 2^22 + 2^21)) (uint16, built by the
// compiler from the exact root). Over its cell a seed is within 2^21 / (2 sqrt(2^30)) + 1
// = 33 of sqrt(a).
inline constexpr int kSqrtSeedFirst = 256;
inline constexpr int kSqrtSeedCells = 768;
struct SqrtSeeds {
  std::uint16_t v[kSqrtSeedCells];
};
constexpr SqrtSeeds make_sqrt_seeds() {
  SqrtSeeds t{};
  for (int i = 0; i < kSqrtSeedCells; ++i) {
    const auto idx = static_cast<std::uint64_t>(kSqrtSeedFirst + i);
    t.v[i] = static_cast<std::uint16_t>(isqrt_floor_digits((idx << 22) + (std::uint64_t{1} << 21)).root);
  }
  return t;
}
inline constexpr SqrtSeeds kSqrtSeeds = make_sqrt_seeds();

// The same result as isqrt_floor_digits, in fixed work, in 32-bit operations but two
// products: normalise n by an even shift to m in [2^62, 2^64) (m = n 2^(2k)), then one
// step of the Karatsuba square root (P. Zimmermann, "Karatsuba Square Root", INRIA RR-3805,
// 1999) on the base-2^16 digits m = a 2^32 + a1 2^16 + a0, a = the top 32 bits, a >= 2^30:
//   the top half's root s1 = floor(sqrt(a)) and remainder r1 = a - s1^2 <= 2 s1:
//     the cell's seed s0 (|s0 - sqrt(a)| <= 33, s0 >= 2^15), one Newton step
//     floor((s0 + floor(a / s0)) / 2) = floor(x1), x1 = (s0 + a / s0) / 2, and
//     0 <= x1 - sqrt(a) = (s0 - sqrt(a))^2 / (2 s0) <= 33^2 / 2^16 < 1: the step gives
//     s1 or s1 + 1 (at most 2^16, held at 2^16 - 1 >= s1), one fix-up down (one UDIV);
//   q, u = divmod(r1 2^16 + a1, 2 s1): the numerator < 2^33, so its half
//     h = r1 2^15 + floor(a1 / 2) < 2^32 is divided by s1 instead (one UDIV):
//     floor((2h + b) / (2 s1)) = floor(h / s1) for b in {0, 1}, u = 2 (h mod s1) + b;
//   s = s1 2^16 + q, r = u 2^16 + a0 - q^2; if r < 0: r += 2 s - 1, s -= 1. With a >= 2^30
//   (the normalisation) the theorem of the paper makes s = floor(sqrt(m)) after this one
//   correction. The root of n is the root of m shifted back (floor(floor(x 2^k) / 2^k) =
//   floor(x)), its remainder n - root^2 (one UMULL).
// Tested bit for bit against isqrt_floor_digits (test_fixed_math.cpp), at both ends of
// every seed cell at every shift among others, and the top half's root over every
// 32-bit cell end (FixedMath.KaratsubaTopHalfRootIsExact).
// The normalised root: s = floor(sqrt(m)) and r = m - s^2 of m = n 2^(2k), k = half
// the leading zeros of n (n >= 1).
struct IsqrtNorm {
  std::uint32_t s;  // < 2^32: m < 2^64
  std::int64_t r;   // 0 <= r <= 2 s
  int k;
};
constexpr IsqrtNorm isqrt_norm(std::uint64_t n) {
  const int k = __builtin_clzll(n) >> 1;
  const std::uint64_t m = n << (2 * k);
  const auto a = static_cast<std::uint32_t>(m >> 32);  // [2^30, 2^32)
  const auto lo = static_cast<std::uint32_t>(m);
  const std::uint32_t s0 = kSqrtSeeds.v[(a >> 22) - kSqrtSeedFirst];
  std::uint32_t s1 = (s0 + a / s0) >> 1;  // floor(sqrt(a)) or one more
  if (s1 > 0xFFFFU) s1 = 0xFFFFU;
  if (s1 * s1 > a) --s1;
  const std::uint32_t r1 = a - s1 * s1;            // <= 2 s1 < 2^17
  const std::uint32_t h = (r1 << 15) | (lo >> 17);  // floor((r1 2^16 + a1) / 2)
  const std::uint32_t q = h / s1;                   // <= 2^16
  const std::uint32_t u = ((h - q * s1) << 1) | ((lo >> 16) & 1U);  // < 2 s1
  std::uint64_t s = (std::uint64_t{s1} << 16) + q;
  std::int64_t r = static_cast<std::int64_t>((std::uint64_t{u} << 16) | (lo & 0xFFFFU)) -
                   static_cast<std::int64_t>(std::uint64_t{q} * q);
  if (r < 0) {
    r += static_cast<std::int64_t>(2 * s) - 1;
    --s;
  }
  return {static_cast<std::uint32_t>(s), r, k};
}
constexpr IsqrtResult isqrt_floor(std::uint64_t n) {
  if (n == 0U) return {0, 0};
  const IsqrtNorm x = isqrt_norm(n);
  if (x.k == 0) return {x.s, static_cast<std::uint64_t>(x.r)};
  const std::uint32_t root = x.s >> x.k;
  return {root, n - std::uint64_t{root} * root};
}

// round(sqrt(n)) = floor(sqrt(n) + 1/2) (no tie: (j + 1/2)^2 is not an integer), <= 2^32,
// without the remainder of the shifted-back root: for k >= 1, floor(2 sqrt(n)) =
// floor(floor(sqrt(n) 2^k) 2^(1-k)) = s >> (k - 1) (nested floors by an integer), and
// floor(sqrt(n) + 1/2) = floor((floor(2 sqrt(n)) + 1) / 2); for k = 0 the root is s and
// it rounds up exactly when r > s (n - s^2 > s <=> sqrt(n) > s + 1/2).
// Tested against isqrt_floor_digits' root and remainder (test_fixed_math.cpp).
constexpr std::uint64_t isqrt_round(std::uint64_t n) {
  if (n == 0U) return 0;
  const IsqrtNorm x = isqrt_norm(n);
  if (x.k == 0) return std::uint64_t{x.s} + (x.r > static_cast<std::int64_t>(x.s) ? 1U : 0U);
  const std::uint32_t twice = x.s >> (x.k - 1);  // floor(2 sqrt(n)) < 2^32
  return (twice >> 1) + (twice & 1U);            // (twice + 1) >> 1 without the 32-bit carry
}

}  // namespace detail

// sqrt of Fixed<Fx> as Fixed<Fr>: round(sqrt(raw 2^(2 Fr - Fx))). Rounds to
// nearest with no tie possible ((r + 1/2)^2 is not an integer). A negative
// input gives 0 and counts a domain event. sqrt_of(x) keeps x's format,
// sqrt_of<Fr>(x) gives Fixed<Fr>.
inline constexpr int kSameFormat = -1;
template <int FrOpt = kSameFormat, int Fx, int Fr = (FrOpt == kSameFormat ? Fx : FrOpt)>
constexpr Fixed<Fr> sqrt_of(Fixed<Fx> x, SatCounter& c) {
  static_assert(2 * Fr >= Fx, "sqrt_of: the result format needs 2 Fr >= Fx (an integer radicand)");
  if (x.raw() <= 0) {
    if (x.raw() < 0) detail::bump(c.domain);
    return Fixed<Fr>::zero();
  }
  constexpr int e = 2 * Fr - Fx;
  const auto raw = static_cast<std::uint64_t>(x.raw());
  // Up to e = 33 the radicand raw 2^e fits 64 bits. Beyond, raw 2^e >= 2^62
  // saturates (sqrt >= 2^31) and anything smaller still fits.
  if constexpr (e >= 62) {
    detail::bump(c.saturated);
    return Fixed<Fr>::max();
  } else {
    if constexpr (e > 33) {
      if ((raw >> (62 - e)) != 0U) {
        detail::bump(c.saturated);
        return Fixed<Fr>::max();
      }
    }
    const std::uint64_t rounded = detail::isqrt_round(raw << e);
    return Fixed<Fr>::from_raw(detail::from_sign_magnitude(false, rounded, c));
  }
}

// ---- angle ----------------------------------------------------------------------

// A binary angle: 2^32 per turn. Unsigned arithmetic wraps modulo 2^32, which
// is the angle's own wrap: theta + omega Ts needs no wrap_two_pi.
struct Angle {
  std::uint32_t turns_u32 = 0;
  friend constexpr bool operator==(Angle a, Angle b) { return a.turns_u32 == b.turns_u32; }
  friend constexpr bool operator!=(Angle a, Angle b) { return a.turns_u32 != b.turns_u32; }
};

constexpr Angle angle_add(Angle a, Angle b) { return {a.turns_u32 + b.turns_u32}; }
constexpr Angle angle_sub(Angle a, Angle b) { return {a.turns_u32 - b.turns_u32}; }

// The angle as signed turns in [-1/2, 1/2) (Q32, exact): the wrap_pi of the core.
constexpr Fixed<32> signed_turns(Angle a) {
  const std::uint32_t u = a.turns_u32;
  if (u < 0x80000000U) return Fixed<32>::from_raw(static_cast<std::int32_t>(u));
  if (u == 0x80000000U) return Fixed<32>::min();
  return Fixed<32>::from_raw(-static_cast<std::int32_t>(0U - u));
}

// Signed turns (any Q32 value) back to the angle: exact, modulo one turn.
constexpr Angle angle_from_turns(Fixed<32> t) { return {static_cast<std::uint32_t>(t.raw())}; }

namespace detail {
inline constexpr std::int64_t kPiQ29 = 1686629713;      // round(pi 2^29)
inline constexpr std::int64_t kInvTwoPiQ33 = 1367130551;  // round(2^33 / (2 pi))
}  // namespace detail

// Radians (Fixed<F>, any value) to the angle modulo one turn, rounded to the
// nearest 2^-32 turn. The constant 1/(2 pi) carries a relative error of 3.7e-10:
// within +-4 pi the result is within 4 angle LSB (2^-32 turn) of exact.
template <int F>
constexpr Angle angle_from_radians(Fixed<F> rad) {
  const std::int64_t p = std::int64_t{rad.raw()} * detail::kInvTwoPiQ33;  // turns * 2^(33+F)
  // 2^32 turns = p 2^-(F+1); only the low 32 bits (mod 2^32) matter
  const std::int64_t t = detail::round_shift_i64(p, F + 1);  // F + 1 <= 63
  return {static_cast<std::uint32_t>(static_cast<std::uint64_t>(t))};
}

// The angle as radians in [0, 2 pi]: Fixed<28> (2 pi needs 3 integer bits),
// error <= 1 LSB of Q28 (pi_Q29's own rounding plus the final one).
constexpr Fixed<28> radians_q28(Angle a) {
  const std::uint64_t p = std::uint64_t{a.turns_u32} * static_cast<std::uint64_t>(detail::kPiQ29);  // < 2^63
  return Fixed<28>::from_raw(static_cast<std::int32_t>(detail::round_down_shift(p, 32)));  // <= 2 pi 2^28 < 2^31
}

// ---- sin / cos --------------------------------------------------------------------

struct SinCosQ30 {
  Fixed<30> s;
  Fixed<30> c;
};

namespace detail {

inline constexpr int kSinCells = 2048;  // per quarter turn (8 KB of flash: sin d = d is exact enough)

struct QuarterSineTable {
  std::int32_t v[kSinCells + 1];
};

// round(sin(k pi / 4096) 2^30) for k = 0..2048, evaluated by the compiler
// (constant initialisation: no double arithmetic at run time). Taylor series to
// x^27 on [0, pi/2]: truncation < 1e-19, double rounding ~1e-16, far below the
// half LSB of Q30 (4.7e-10).
constexpr QuarterSineTable make_quarter_sine_table() {
  QuarterSineTable t{};
  constexpr double kPi = 3.14159265358979323846;
  for (int k = 0; k <= kSinCells; ++k) {
    const double x = kPi * static_cast<double>(k) / (2.0 * kSinCells);
    double term = x;
    double sum = x;
    for (int n = 1; n <= 13; ++n) {
      term *= -x * x / static_cast<double>((2 * n) * (2 * n + 1));
      sum += term;
    }
    const double scaled = sum * 1073741824.0;  // 2^30
    t.v[k] = static_cast<std::int32_t>(scaled + 0.5);  // scaled >= 0
  }
  return t;
}

inline constexpr QuarterSineTable kQuarterSine = make_quarter_sine_table();


}  // namespace detail

// sin and cos of the angle, Q30. Table of sin at 2048 cells per quadrant, then
// the angle-addition formula with the cell offset delta < pi/4096:
//   sin(a + d) = sin a + cos a sin d - sin a (1 - cos d)
//   cos(a + d) = cos a - sin a sin d - cos a (1 - cos d)
// sin d = d, 1 - cos d = d^2/2 (dropped terms d^3/6 < 7.6e-11, 0.08 LSB of Q30, and
// d^4/24 < 1.5e-14), in Q31, both sums rounded once. (Until issue 10's sixth round: 256
// cells and sin d = d - d^3/6, two products more per call.) Results are clamped to [-1, 1] (never beyond the
// true value). Error <= 2 LSB of Q30 everywhere; 0 at the quadrant points.
constexpr SinCosQ30 sin_cos(Angle a) {
  const std::uint32_t th = a.turns_u32;
  const std::uint32_t quadrant = th >> 30;
  const std::uint32_t phi = th & 0x3FFFFFFFU;
  const std::uint32_t k = phi >> 19;       // cell, 0..2047
  const std::uint32_t f = phi & 0x7FFFFU;  // offset in the cell, 2^-32 turn
  // The integers of the form before issue 10's fourth round (round_down_shift on uint64,
  // int64 sums and clamps), in 32-bit values where they fit and one UMULL / SMULL per
  // product: round_down_shift(x, n) = (x + 2^(n-1)) >> n for these x (no overflow);
  // the ranges are below. Bit for bit the same results (test SinCosEqualsThe64BitForm).
  const auto umul = [](std::uint32_t x, std::uint32_t y) { return std::uint64_t{x} * y; };
  // delta = f 2 pi 2^-32 rad, in Q31: f pi (f pi_Q29 < 2^51), d < 2^21
  const auto d = static_cast<std::uint32_t>((umul(f, static_cast<std::uint32_t>(detail::kPiQ29)) + (1U << 28)) >> 29);
  const auto d2 = static_cast<std::uint32_t>((umul(d, d) + (1U << 30)) >> 31);  // delta^2, Q31, < 2^11
  const std::uint32_t sin_d = d;                       // < 2^21
  const std::uint32_t one_m_cos_d = (d2 + 1U) >> 1;  // < 2^10
  const auto sa = static_cast<std::uint32_t>(detail::kQuarterSine.v[k]);  // [0, 2^30]
  const auto ca = static_cast<std::uint32_t>(detail::kQuarterSine.v[detail::kSinCells - static_cast<int>(k)]);
  // sin: x = ca sin_d - sa (1 - cos d), |x| < 2^51; round(x 2^-31) ties up as
  // floor((x + 2^30) 2^-31), |.| < 2^20: the low word of the shift is the result
  const std::int64_t x = static_cast<std::int64_t>(umul(ca, sin_d)) - static_cast<std::int64_t>(umul(sa, one_m_cos_d));
  const auto rs = static_cast<std::int32_t>(detail::floor_shift<31>(x + (std::int64_t{1} << 30)));
  // cos: y = sa sin_d + ca (1 - cos d) >= 0, < 2^52: round(y 2^-31) = (y + 2^30) >> 31 < 2^21
  const auto rc = static_cast<std::int32_t>((umul(sa, sin_d) + umul(ca, one_m_cos_d) + (1U << 30)) >> 31);
  // sa + rs and ca - rc within (-2^21, 2^30 + 2^21): int32, clamped to [-1, 1] there. Each
  // can leave [-1, 1] on one side only: sa >= 0 and |rs| < 2^20 keep sa + rs > -2^20, and
  // rc >= 0 (a sum of non-negative terms) keeps ca - rc <= ca <= 2^30: one compare each,
  // the same integers as the two-sided clamp (test SinCosEqualsThe64BitForm).
  const std::int32_t s_raw = static_cast<std::int32_t>(sa) + rs;
  const std::int32_t c_raw = static_cast<std::int32_t>(ca) - rc;
  const std::int32_t s = s_raw > (1 << 30) ? (1 << 30) : s_raw;
  const std::int32_t co = c_raw < -(1 << 30) ? -(1 << 30) : c_raw;
  const std::int32_t s32 = s;
  const std::int32_t c32 = co;
  switch (quadrant) {
    case 0U: return {Fixed<30>::from_raw(s32), Fixed<30>::from_raw(c32)};
    case 1U: return {Fixed<30>::from_raw(c32), Fixed<30>::from_raw(-s32)};
    case 2U: return {Fixed<30>::from_raw(-s32), Fixed<30>::from_raw(-c32)};
    default: return {Fixed<30>::from_raw(-c32), Fixed<30>::from_raw(s32)};
  }
}

}  // namespace fuelpump::core::fixed
