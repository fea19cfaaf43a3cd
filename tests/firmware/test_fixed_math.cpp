// Property tests of sqrt, the binary angle and sin/cos on the fixed-point
// type, against exact integer and long double references, with the error
// bounds stated in fixed_math.hpp and docs/fixed_point.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>

#include "fuelpump/core/fixed/fixed_math.hpp"
#include "test_fixed_reference.hpp"

namespace fx = fuelpump::core::fixed;
using fx::Angle;
using fx::Fixed;
using fx::SatCounter;
using fx::test::Int128;
using fx::test::RawGenerator;

namespace {

constexpr long double kPiL = 3.14159265358979323846264338327950288L;

// round(sqrt(n)) by exact integer arithmetic (n < 2^126).
Int128 isqrt_round_reference(Int128 n) {
  auto r = static_cast<Int128>(std::sqrt(static_cast<long double>(n)));
  while (r * r > n) --r;
  while ((r + 1) * (r + 1) <= n) ++r;
  // round to nearest: sqrt(n) > r + 1/2  <=>  4 n > 4 r^2 + 4 r + 1
  if (4 * n > 4 * r * r + 4 * r + 1) ++r;
  return r;
}

template <int Fr, int Fx>
void check_sqrt() {
  constexpr int e = 2 * Fr - Fx;
  static_assert(e <= 90, "reference range");
  long mismatches = 0;
  long cases = 0;
  long saturated = 0;
  long double max_err = 0;
  std::int32_t first = 0;
  auto check = [&](std::int32_t a) {
    SatCounter c;
    const Fixed<Fr> r = fx::sqrt_of<Fr>(Fixed<Fx>::from_raw(a), c);
    ++cases;
    if (a < 0) {
      if (r.raw() != 0 || c.domain != 1U || c.saturated != 0U) {
        if (mismatches++ == 0) first = a;
      }
      return;
    }
    const Int128 n = Int128{a} << e;
    const Int128 want = isqrt_round_reference(n);
    const bool sat = want > INT32_MAX;
    if (r.raw() != (sat ? INT32_MAX : static_cast<std::int32_t>(want)) || c.saturated != (sat ? 1U : 0U) ||
        c.domain != 0U) {
      if (mismatches++ == 0) first = a;
    }
    if (sat) {
      ++saturated;
    } else {
      const long double err = std::fabs(static_cast<long double>(r.raw()) - std::sqrt(static_cast<long double>(n)));
      if (err > max_err) max_err = err;
    }
  };
  for (std::int32_t a : fx::test::edge_values()) check(a);
  // perfect squares and their neighbours: where a floor-based root would err
  for (std::int64_t k = 1; k < (std::int64_t{1} << 16); k += 7) {
    for (std::int64_t d = -1; d <= 1; ++d) {
      const std::int64_t v = k * k + d;
      if (v >= 0 && v <= INT32_MAX) check(static_cast<std::int32_t>(v));
    }
  }
  RawGenerator gen(0x5C47U + Fr * 64U + Fx);
  for (int i = 0; i < fx::test::kRandomCases; ++i) check(gen());
  std::printf("[fixed] sqrt Q%d -> Q%-18d cases %ld, saturated %ld, max error %.6Lf LSB\n", Fx, Fr, cases, saturated,
              max_err);
  EXPECT_EQ(mismatches, 0) << "first mismatch at raw " << first;
  EXPECT_LE(max_err, 0.5L);
}

}  // namespace

TEST(FixedMath, SqrtIsCorrectlyRounded) {
  check_sqrt<0, 0>();
  check_sqrt<16, 16>();
  check_sqrt<24, 24>();
  check_sqrt<31, 31>();
  check_sqrt<16, 31>();   // e = 1 (odd)
  check_sqrt<20, 24>();   // current^2 in Q24 -> Q20
  check_sqrt<33, 32>();   // e = 34: the "does not fit 64 bits" path
  check_sqrt<40, 30>();   // e = 50
  check_sqrt<46, 31>();   // e = 61
  check_sqrt<45, 28>();   // e = 62: always saturates (positive inputs)
  check_sqrt<62, 62>();   // e = 62
}

// The fast integer root (normalise, the top half's root by a seed and one Newton step,
// one Karatsuba step) against the digit-by-digit one, bit for bit (root and remainder): every power of
// two and its neighbours, squares and their neighbours at every bit length, the
// top of the range, and random 64-bit values of every bit length.
TEST(FixedMath, FastIntegerRootEqualsDigitByDigit) {
  namespace d = fx::detail;
  long n_cases = 0;
  auto check = [&n_cases](std::uint64_t n) {
    const d::IsqrtResult a = d::isqrt_floor(n);
    const d::IsqrtResult b = d::isqrt_floor_digits(n);
    ++n_cases;
    ASSERT_EQ(a.root, b.root) << n;
    ASSERT_EQ(a.rem, b.rem) << n;
    // the rounded root without a remainder: round(sqrt(n)) = root + (n - root^2 > root)
    ASSERT_EQ(d::isqrt_round(n), b.root + (b.rem > b.root ? 1U : 0U)) << n;
  };
  for (std::uint64_t n : {std::uint64_t{0}, std::uint64_t{1}, std::uint64_t{2}, std::uint64_t{3}, std::uint64_t{UINT64_MAX},
                          std::uint64_t{UINT64_MAX - 1U}, std::uint64_t{0xFFFFFFFE00000001ULL}, std::uint64_t{0xFFFFFFFE00000000ULL}})
    check(n);
  for (int b = 0; b < 64; ++b) {
    const std::uint64_t p = std::uint64_t{1} << b;
    for (std::uint64_t dlt = 0; dlt < 4; ++dlt) {
      check(p + dlt);
      check(p - dlt);
    }
  }
  for (int b = 1; b <= 32; ++b) {
    for (std::uint64_t r : {(std::uint64_t{1} << b) - 1U, (std::uint64_t{1} << (b - 1)) + 1U,
                            (std::uint64_t{1} << (b - 1)) + (std::uint64_t{1} << (b - 1)) / 3U}) {
      const std::uint64_t sq = r * r;
      check(sq);
      check(sq - 1U);
      check(sq + 1U);
      check(sq + 2U * r);  // (r + 1)^2 - 1
    }
  }
  // both ends of every seed cell (the top 10 bits of the normalised radicand), with
  // low bits all zero and all one, at every even normalising shift
  for (std::uint64_t cell = d::kSqrtSeedFirst; cell < d::kSqrtSeedFirst + d::kSqrtSeedCells; ++cell) {
    const std::uint64_t lo = cell << 54;
    const std::uint64_t hi = ((cell + 1U) << 54) - 1U;
    for (int shift = 0; shift < 64; shift += 2) {
      check(lo >> shift);
      check(hi >> shift);
      check((lo | 0x3FFFFFFFFFFFFFULL) >> shift);
      check((hi & ~0x3FFFFFFFFFFFFFULL) >> shift);
    }
  }
  std::mt19937_64 rng(0x5A7U);
  for (int i = 0; i < 2000000; ++i) {
    const std::uint64_t x = rng();
    check(x >> (i % 64));
  }
  std::printf("[fixed] fast integer root: %ld cases equal to digit by digit\n", n_cases);
}

// The Karatsuba root's top half (a = the top 32 bits of the normalised radicand): its
// seed-and-Newton root and the one fix-up must give floor(sqrt(a)) for every a, and the
// one correction the whole root. Checked against the digit-by-digit root where both
// are most likely to be off by one: a = s^2 - 1, s^2, s^2 + 2s (the ends of each root's
// interval) for every 16-bit root s of a normalised a, and a on a stride through
// [2^30, 2^32), each with the low half 0, all ones and 2^31 (q and the correction at
// their extremes).
TEST(FixedMath, KaratsubaTopHalfRootIsExact) {
  namespace d = fx::detail;
  long n_cases = 0;
  auto check = [&n_cases](std::uint64_t a) {
    for (std::uint64_t lo : {std::uint64_t{0}, std::uint64_t{0xFFFFFFFFU}, std::uint64_t{0x80000000U}}) {
      const std::uint64_t m = (a << 32) | lo;
      const d::IsqrtResult x = d::isqrt_floor(m);
      const d::IsqrtResult y = d::isqrt_floor_digits(m);
      ++n_cases;
      ASSERT_EQ(x.root, y.root) << m;
      ASSERT_EQ(x.rem, y.rem) << m;
    }
  };
  for (std::uint64_t s = 1U << 15; s < (1U << 16); ++s) {
    check(s * s - 1U < (std::uint64_t{1} << 30) ? (std::uint64_t{1} << 30) : s * s - 1U);
    check(s * s);
    check(s * s + 2U * s);
  }
  for (std::uint64_t a = std::uint64_t{1} << 30; a < (std::uint64_t{1} << 32); a += 4093U) check(a);
  check(0xFFFFFFFFU);
  std::printf("[fixed] Karatsuba root, top half: %ld cases equal to digit by digit\n", n_cases);
}

TEST(FixedMath, SqrtIsMonotoneAcrossTheWholeRange) {
  SatCounter c;
  std::int32_t prev = 0;
  for (std::int64_t a = 0; a <= INT32_MAX; a += 9973) {
    const std::int32_t r = fx::sqrt_of(Fixed<24>::from_raw(static_cast<std::int32_t>(a)), c).raw();
    ASSERT_GE(r, prev) << a;
    prev = r;
  }
  EXPECT_TRUE(c.clean());
}

// ---- angle ------------------------------------------------------------------------

TEST(FixedMath, SignedTurnsIsTheExactWrapToHalfATurn) {
  std::mt19937_64 rng(0xA9CU);
  auto check = [](std::uint32_t u) {
    const std::int64_t want = u < 0x80000000U ? std::int64_t{u} : std::int64_t{u} - (std::int64_t{1} << 32);
    const Fixed<32> t = fx::signed_turns(Angle{u});
    ASSERT_EQ(t.raw(), want) << u;
    ASSERT_EQ(fx::angle_from_turns(t).turns_u32, u);
  };
  for (std::uint32_t u : {0U, 1U, 0x7FFFFFFFU, 0x80000000U, 0x80000001U, 0xFFFFFFFFU}) check(u);
  for (int i = 0; i < fx::test::kRandomCases; ++i) check(static_cast<std::uint32_t>(rng()));
  EXPECT_EQ(fx::angle_add(Angle{0xFFFFFFFFU}, Angle{2U}).turns_u32, 1U);  // wraps like the angle does
  EXPECT_EQ(fx::angle_sub(Angle{1U}, Angle{2U}).turns_u32, 0xFFFFFFFFU);
}

template <int F>
void check_angle_from_radians() {
  RawGenerator gen(0x4AD0U + F);
  long double max_err_within_2turns = 0;
  long double max_excess = 0;
  for (int i = 0; i < fx::test::kRandomCases; ++i) {
    const std::int32_t raw = gen();
    const Angle a = fx::angle_from_radians(Fixed<F>::from_raw(raw));
    const long double turns = std::ldexp(static_cast<long double>(raw), -F) / (2 * kPiL);
    const long double want = std::ldexp(turns, 32);
    // circular difference in angle LSB (2^-32 turn)
    long double diff = std::fmod(static_cast<long double>(a.turns_u32) - want, 4294967296.0L);
    if (diff > 2147483648.0L) diff -= 4294967296.0L;
    if (diff < -2147483648.0L) diff += 4294967296.0L;
    const long double err = std::fabs(diff);
    // stated bound: 1/2 LSB of rounding plus 1 LSB per turn of |angle| (the constant's error)
    const long double excess = err - (0.5L + std::fabs(turns));
    if (excess > max_excess) max_excess = excess;
    if (std::fabs(turns) <= 2 && err > max_err_within_2turns) max_err_within_2turns = err;
  }
  std::printf("[fixed] angle_from_radians Q%-9d max error within +-4 pi %.3Lf LSB (2^-32 turn)\n", F,
              max_err_within_2turns);
  EXPECT_LE(max_excess, 0.0L);
  EXPECT_LE(max_err_within_2turns, 2.5L);
}

TEST(FixedMath, AngleFromRadiansWithinItsBound) {
  check_angle_from_radians<28>();
  check_angle_from_radians<24>();
  check_angle_from_radians<16>();
  check_angle_from_radians<62>();
  check_angle_from_radians<0>();
}

TEST(FixedMath, RadiansQ28WithinOneLsb) {
  std::mt19937_64 rng(0x28U);
  long double max_err = 0;
  auto check = [&](std::uint32_t u) {
    const long double want = std::ldexp(static_cast<long double>(u) * 2 * kPiL, 28 - 32);
    const long double err = std::fabs(static_cast<long double>(fx::radians_q28(Angle{u}).raw()) - want);
    if (err > max_err) max_err = err;
  };
  for (std::uint32_t u : {0U, 1U, 0x40000000U, 0x80000000U, 0xFFFFFFFFU}) check(u);
  for (int i = 0; i < fx::test::kRandomCases; ++i) check(static_cast<std::uint32_t>(rng()));
  std::printf("[fixed] radians_q28 max error %.3Lf LSB\n", max_err);
  EXPECT_LE(max_err, 1.0L);
}

// ---- sin / cos --------------------------------------------------------------------

namespace {

struct TrigStats {
  long cases = 0;
  long double max_sin = 0, max_cos = 0, max_norm = 0;
  void check(std::uint32_t u) {
    const fx::SinCosQ30 sc = fx::sin_cos(Angle{u});
    const long double x = static_cast<long double>(u) * (2 * kPiL) / 4294967296.0L;
    const long double es = std::fabs(static_cast<long double>(sc.s.raw()) - std::ldexp(std::sin(x), 30));
    const long double ec = std::fabs(static_cast<long double>(sc.c.raw()) - std::ldexp(std::cos(x), 30));
    const long double s = std::ldexp(static_cast<long double>(sc.s.raw()), -30);
    const long double c = std::ldexp(static_cast<long double>(sc.c.raw()), -30);
    const long double en = std::ldexp(std::fabs(s * s + c * c - 1), 30);
    ++cases;
    if (es > max_sin) max_sin = es;
    if (ec > max_cos) max_cos = ec;
    if (en > max_norm) max_norm = en;
    if (std::abs(sc.s.raw()) > (1 << 30) || std::abs(sc.c.raw()) > (1 << 30)) ++beyond_one;
  }
  long beyond_one = 0;
};

}  // namespace

TEST(FixedMath, SinCosWithinTwoLsbOverTheWholeTurn) {
  TrigStats st;
  // a sweep over the whole turn (prime stride: every cell, every offset class)
  for (std::uint64_t u = 0; u <= 0xFFFFFFFFU; u += 1021U) st.check(static_cast<std::uint32_t>(u));
  // both ends of every cell (8192 cells of 2^19) and the quadrant points
  for (std::uint32_t cell = 0; cell < 8192U; ++cell) {
    for (std::uint32_t off = 0; off < 48U; ++off) {
      st.check((cell << 19) + off);
      st.check((cell << 19) + 0x7FFFFU - off);
    }
  }
  std::mt19937_64 rng(0x51CU);
  for (int i = 0; i < fx::test::kRandomCases; ++i) st.check(static_cast<std::uint32_t>(rng()));
  std::printf("[fixed] sin_cos %ld angles: max error sin %.3Lf, cos %.3Lf LSB of Q30; |s^2+c^2-1| <= %.3Lf LSB\n",
              st.cases, st.max_sin, st.max_cos, st.max_norm);
  EXPECT_GT(st.cases, 4000000);
  EXPECT_LE(st.max_sin, 2.0L);
  EXPECT_LE(st.max_cos, 2.0L);
  EXPECT_LE(st.max_norm, 4.0L);
  EXPECT_EQ(st.beyond_one, 0);
}

namespace {
// sin_cos as it was before issue 10's fourth round (uint64 round_down_shift, int64 sums
// and clamps): the reference of the 32-bit form, which must give the same integers.
fx::SinCosQ30 sin_cos_64bit_form(Angle a) {
  namespace d = fx::detail;
  const std::uint32_t th = a.turns_u32;
  const std::uint32_t quadrant = th >> 30;
  const std::uint32_t phi = th & 0x3FFFFFFFU;
  const std::uint32_t k = phi >> 19;  // 2048 cells per quadrant
  const std::uint32_t f = phi & 0x7FFFFU;
  const std::uint64_t dl = d::round_down_shift(std::uint64_t{f} * static_cast<std::uint64_t>(d::kPiQ29), 29);
  const std::uint64_t d2 = d::round_down_shift(dl * dl, 31);
  const auto sin_d = static_cast<std::int64_t>(dl);  // sin d = d (d^3/6 < 0.08 LSB)
  const auto one_m_cos_d = static_cast<std::int64_t>(d::round_down_shift(d2, 1));
  const std::int64_t sa = d::kQuarterSine.v[k];
  const std::int64_t ca = d::kQuarterSine.v[d::kSinCells - static_cast<int>(k)];
  const auto clamp1 = [](std::int64_t x) {
    constexpr std::int64_t kOne = std::int64_t{1} << 30;
    return x > kOne ? kOne : (x < -kOne ? -kOne : x);
  };
  const std::int64_t s = clamp1(sa + d::round_shift_i64(ca * sin_d - sa * one_m_cos_d, 31));
  const std::int64_t co = clamp1(ca - d::round_shift_i64(sa * sin_d + ca * one_m_cos_d, 31));
  const auto s32 = static_cast<std::int32_t>(s);
  const auto c32 = static_cast<std::int32_t>(co);
  switch (quadrant) {
    case 0U: return {Fixed<30>::from_raw(s32), Fixed<30>::from_raw(c32)};
    case 1U: return {Fixed<30>::from_raw(c32), Fixed<30>::from_raw(-s32)};
    case 2U: return {Fixed<30>::from_raw(-s32), Fixed<30>::from_raw(-c32)};
    default: return {Fixed<30>::from_raw(-c32), Fixed<30>::from_raw(s32)};
  }
}
}  // namespace

// The 32-bit form of sin_cos gives the integers of the 64-bit one: a sweep over the
// whole turn (prime stride), both ends of every cell, the quadrant points, random angles.
TEST(FixedMath, SinCosEqualsThe64BitForm) {
  long n = 0;
  auto check = [&n](std::uint32_t u) {
    const fx::SinCosQ30 a = fx::sin_cos(Angle{u});
    const fx::SinCosQ30 b = sin_cos_64bit_form(Angle{u});
    ++n;
    ASSERT_EQ(a.s.raw(), b.s.raw()) << u;
    ASSERT_EQ(a.c.raw(), b.c.raw()) << u;
  };
  for (std::uint64_t u = 0; u <= 0xFFFFFFFFU; u += 1021U) check(static_cast<std::uint32_t>(u));
  for (std::uint32_t cell = 0; cell < 8192U; ++cell) {
    for (std::uint32_t off = 0; off < 64U; ++off) {
      check((cell << 19) + off);
      check((cell << 19) + 0x7FFFFU - off);
    }
  }
  std::mt19937_64 rng(0x5C64U);
  for (int i = 0; i < 1000000; ++i) check(static_cast<std::uint32_t>(rng()));
  std::printf("[fixed] sin_cos: %ld angles equal to the 64-bit form\n", n);
}

TEST(FixedMath, SinCosExactAtTheQuadrantPoints) {
  constexpr std::int32_t kOne = 1 << 30;
  const std::uint32_t q = 0x40000000U;
  const std::int32_t want[4][2] = {{0, kOne}, {kOne, 0}, {0, -kOne}, {-kOne, 0}};
  for (std::uint32_t i = 0; i < 4U; ++i) {
    const fx::SinCosQ30 sc = fx::sin_cos(Angle{i * q});
    EXPECT_EQ(sc.s.raw(), want[i][0]) << i;
    EXPECT_EQ(sc.c.raw(), want[i][1]) << i;
  }
}

TEST(FixedMath, SinTableIsTheRoundedSine) {
  for (int k = 0; k <= fx::detail::kSinCells; ++k) {
    const long double want = std::round(std::ldexp(std::sin(kPiL * k / (2 * fx::detail::kSinCells)), 30));
    EXPECT_EQ(fx::detail::kQuarterSine.v[k], static_cast<std::int32_t>(want)) << k;
  }
}
