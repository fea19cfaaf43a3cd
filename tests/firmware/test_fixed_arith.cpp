// Property tests of the fixed-point arithmetic against exact references, over
// the whole int32 range: edges (INT32_MIN/MAX, 0, +-1 LSB) crossed with each
// other, and 2e5 random pairs per format combination (fixed seed). Each result
// must equal the correctly rounded, saturated reference bit for bit (ties up for
// products, shifts and sums, ties away for division and the conversion from
// double), and the saturation counter must count exactly the clipped results.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "fuelpump/core/fixed/fixed.hpp"
#include "fuelpump/core/fixed/fixed_float.hpp"
#include "test_fixed_reference.hpp"

namespace fx = fuelpump::core::fixed;
using fx::Fixed;
using fx::SatCounter;
using fx::test::Expected;
using fx::test::Int128;
using fx::test::RawGenerator;

namespace {

// Runs check(a, b) over edges x edges and kRandomCases random pairs.
template <typename Check>
void for_pairs(std::uint64_t seed, Check check) {
  const auto edges = fx::test::edge_values();
  for (std::int32_t a : edges) {
    for (std::int32_t b : edges) check(a, b);
  }
  RawGenerator gen(seed);
  for (int i = 0; i < fx::test::kRandomCases; ++i) {
    const std::int32_t a = gen();
    const std::int32_t b = gen();
    check(a, b);
    check(a, edges[static_cast<std::size_t>(i) % edges.size()]);
  }
}

// Statistics of one op: mismatches against the reference, worst error in LSB
// of the result (unsaturated cases) and how many cases saturated.
struct Stats {
  long mismatches = 0;
  long cases = 0;
  long saturated = 0;
  long double max_err_lsb = 0;
  std::int32_t first_a = 0, first_b = 0;
  void record(std::int32_t a, std::int32_t b, const Expected& want, std::int32_t got, const SatCounter& c,
              long double exact_lsb) {
    ++cases;
    const bool counted_ok = c.saturated == (want.saturated ? 1U : 0U) && c.div_by_zero == 0U;
    if (got != want.raw || !counted_ok) {
      if (mismatches == 0) {
        first_a = a;
        first_b = b;
      }
      ++mismatches;
    }
    if (want.saturated) {
      ++saturated;
    } else {
      const long double err = std::fabs(static_cast<long double>(got) - exact_lsb);
      if (err > max_err_lsb) max_err_lsb = err;
    }
  }
  // tolerance: 1/2 LSB, plus the reference's own rounding where it has one
  void report(const char* what, long double tolerance_lsb = 0.5L) const {
    std::printf("[fixed] %-28s cases %ld, saturated %ld, max error %.6Lf LSB\n", what, cases, saturated, max_err_lsb);
    EXPECT_EQ(mismatches, 0) << what << ": first mismatch at a = " << first_a << ", b = " << first_b;
    EXPECT_LE(max_err_lsb, tolerance_lsb) << what;
    EXPECT_GT(cases, 100000) << what;
  }
};

template <int F>
void check_add_sub() {
  Stats add_stats, sub_stats;
  for_pairs(0xADD0U + F, [&](std::int32_t a, std::int32_t b) {
    SatCounter c;
    const auto s = fx::add(Fixed<F>::from_raw(a), Fixed<F>::from_raw(b), c);
    add_stats.record(a, b, fx::test::clamp_exact(Int128{a} + b), s.raw(), c, static_cast<long double>(a) + b);
    c.reset();
    const auto d = fx::sub(Fixed<F>::from_raw(a), Fixed<F>::from_raw(b), c);
    sub_stats.record(a, b, fx::test::clamp_exact(Int128{a} - b), d.raw(), c, static_cast<long double>(a) - b);
  });
  add_stats.report("add");
  sub_stats.report("sub");
}

template <int Fr, int Fa, int Fb>
void check_mul() {
  Stats st;
  for_pairs(0x5EED0000U + Fr * 4096U + Fa * 64U + Fb, [&](std::int32_t a, std::int32_t b) {
    SatCounter c;
    const Fixed<Fr> p = fx::mul<Fr>(Fixed<Fa>::from_raw(a), Fixed<Fb>::from_raw(b), c);
    const long double exact = std::ldexp(static_cast<long double>(std::int64_t{a} * b), Fr - Fa - Fb);
    st.record(a, b, fx::test::round_up_saturate(exact), p.raw(), c, exact);
  });
  char name[64];
  std::snprintf(name, sizeof name, "mul Q%d x Q%d -> Q%d", Fa, Fb, Fr);
  st.report(name);
}

// Exact reference of round(a 2^s / b), ties away, from 128-bit integers.
Expected div_reference(std::int32_t a, std::int32_t b, int s) {
  Int128 num = a < 0 ? -Int128{a} : Int128{a};
  Int128 den = b < 0 ? -Int128{b} : Int128{b};
  if (s >= 0) {
    num <<= s;
  } else {
    den <<= -s;
  }
  Int128 q = num / den;
  const Int128 r = num % den;
  if (2 * r >= den) ++q;
  return fx::test::clamp_exact(((a < 0) != (b < 0)) ? -q : q);
}

template <int Fr, int Fa, int Fb>
void check_div() {
  static_assert(Fr - Fa + Fb <= 64 && Fr - Fa + Fb >= -64, "reference range");
  Stats st;
  long zero_div = 0;
  for_pairs(0xD1F0000U + Fr * 4096U + Fa * 64U + Fb, [&](std::int32_t a, std::int32_t b) {
    SatCounter c;
    const Fixed<Fr> q = fx::div<Fr>(Fixed<Fa>::from_raw(a), Fixed<Fb>::from_raw(b), c);
    if (b == 0) {
      ++zero_div;
      const std::int32_t want = a > 0 ? INT32_MAX : (a < 0 ? INT32_MIN : 0);
      EXPECT_EQ(q.raw(), want) << a;
      EXPECT_EQ(c.div_by_zero, 1U);
      EXPECT_EQ(c.saturated, 0U);
      return;
    }
    const long double exact = std::ldexp(static_cast<long double>(a), Fr - Fa + Fb) / static_cast<long double>(b);
    st.record(a, b, div_reference(a, b, Fr - Fa + Fb), q.raw(), c, exact);
  });
  char name[64];
  std::snprintf(name, sizeof name, "div Q%d / Q%d -> Q%d", Fa, Fb, Fr);
  // the long double quotient is itself rounded to 64 bits (< 2^-32 LSB here);
  // bit equality with the exact integer reference is the real check
  st.report(name, 0.5L + 1e-9L);
  EXPECT_GT(zero_div, 0);
}

template <int Fd, int Fs>
void check_rescale() {
  Stats st;
  for_pairs(0x5CA1E000U + Fd * 64U + Fs, [&](std::int32_t a, std::int32_t) {
    SatCounter c;
    const Fixed<Fd> r = fx::rescale<Fd>(Fixed<Fs>::from_raw(a), c);
    const long double exact = std::ldexp(static_cast<long double>(a), Fd - Fs);
    st.record(a, 0, fx::test::round_up_saturate(exact), r.raw(), c, exact);
  });
  char name[64];
  std::snprintf(name, sizeof name, "rescale Q%d -> Q%d", Fs, Fd);
  st.report(name);
}

}  // namespace

TEST(FixedArith, AddSubSaturateNeverWrap) {
  check_add_sub<0>();
  check_add_sub<24>();
}

TEST(FixedArith, MulSameFormatIsCorrectlyRounded) {
  check_mul<0, 0, 0>();
  check_mul<16, 16, 16>();
  check_mul<24, 24, 24>();
  check_mul<31, 31, 31>();
  check_mul<62, 62, 62>();
}

TEST(FixedArith, MulMixedFormatsIsCorrectlyRounded) {
  check_mul<20, 24, 15>();  // current x (accel gain) -> voltage-like
  check_mul<1, 59, 10>();   // tiny gain (k_gam2 in Q59) x signal
  check_mul<62, 0, 0>();    // left shift by 62: saturates unless a b == 0
  check_mul<0, 62, 62>();   // right shift by 124: everything rounds to 0
  check_mul<30, 31, 0>();
  check_mul<0, 31, 32>();   // shift 63
  check_mul<0, 32, 32>();   // shift 64: |a b| <= 2^62 is at most 1/4 LSB, always 0
}

TEST(FixedArith, DivIsCorrectlyRoundedAndDefinedAtZero) {
  check_div<0, 0, 0>();
  check_div<16, 16, 16>();
  check_div<24, 24, 24>();
  check_div<31, 31, 31>();
  check_div<24, 20, 4>();    // s = 8
  check_div<40, 0, 0>();     // s = 40: the two-stage path
  check_div<62, 0, 0>();     // s = 62
  check_div<62, 0, 2>();     // s = 64: always saturates (or 0)
  check_div<0, 40, 0>();     // s = -40: always rounds to 0
  check_div<0, 31, 1>();     // s = -30
  check_div<10, 30, 20>();   // s = 0
}

TEST(FixedArith, DivNeverComputesIntMinOverMinusOne) {
  SatCounter c;
  const auto q = fx::div(Fixed<0>::min(), Fixed<0>::from_raw(-1), c);
  EXPECT_EQ(q.raw(), INT32_MAX);
  EXPECT_EQ(c.saturated, 1U);
  const auto q16 = fx::div(Fixed<16>::min(), Fixed<16>::from_raw(-65536), c);  // -32768 / -1
  EXPECT_EQ(q16.raw(), INT32_MAX);
  EXPECT_EQ(c.saturated, 2U);
}

TEST(FixedArith, RescaleRoundsDownAndSaturatesUp) {
  check_rescale<16, 24>();
  check_rescale<24, 16>();
  check_rescale<0, 62>();
  check_rescale<62, 0>();
  check_rescale<31, 30>();
  check_rescale<30, 31>();
}

TEST(FixedArith, RoundingIsTiesUpForShiftsAndTiesAwayForDivision) {
  SatCounter c;
  // Q1 -> Q0: 0.5 -> 1, 1.5 -> 2, -0.5 -> 0, -1.5 -> -1 (up, not away and not to even)
  EXPECT_EQ(fx::rescale<0>(Fixed<1>::from_raw(1), c).raw(), 1);
  EXPECT_EQ(fx::rescale<0>(Fixed<1>::from_raw(3), c).raw(), 2);
  EXPECT_EQ(fx::rescale<0>(Fixed<1>::from_raw(-1), c).raw(), 0);
  EXPECT_EQ(fx::rescale<0>(Fixed<1>::from_raw(-3), c).raw(), -1);
  EXPECT_EQ(fx::rescale<0>(Fixed<2>::from_raw(1), c).raw(), 0);  // 0.25
  EXPECT_EQ(fx::rescale<0>(Fixed<2>::from_raw(-1), c).raw(), 0);
  EXPECT_EQ(fx::rescale<0>(Fixed<2>::from_raw(-3), c).raw(), -1);  // -0.75
  // products: -3 x 0.5 = -1.5 -> -1, 3 x 0.5 -> 2
  EXPECT_EQ(fx::mul<0>(Fixed<0>::from_raw(-3), Fixed<1>::from_raw(1), c).raw(), -1);
  EXPECT_EQ(fx::mul<0>(Fixed<0>::from_raw(3), Fixed<1>::from_raw(1), c).raw(), 2);
  // division: -3 / 2 = -1.5 -> -2, 3 / 2 -> 2 (away from zero, symmetric)
  EXPECT_EQ(fx::div<0>(Fixed<0>::from_raw(-3), Fixed<0>::from_raw(2), c).raw(), -2);
  EXPECT_EQ(fx::div<0>(Fixed<0>::from_raw(3), Fixed<0>::from_raw(2), c).raw(), 2);
  EXPECT_TRUE(c.clean());
}

TEST(FixedArith, NegAbsMinMaxOverEveryEdgeAndRandom) {
  RawGenerator gen(0xAB5U);
  auto check = [](std::int32_t a) {
    SatCounter c;
    const auto n = fx::neg(Fixed<24>::from_raw(a), c);
    const Expected want_n = fx::test::clamp_exact(-Int128{a});
    EXPECT_EQ(n.raw(), want_n.raw);
    EXPECT_EQ(c.saturated, want_n.saturated ? 1U : 0U);
    c.reset();
    const auto m = fx::abs(Fixed<24>::from_raw(a), c);
    const Expected want_m = fx::test::clamp_exact(a < 0 ? -Int128{a} : Int128{a});
    EXPECT_EQ(m.raw(), want_m.raw);
    EXPECT_EQ(c.saturated, want_m.saturated ? 1U : 0U);
  };
  for (std::int32_t a : fx::test::edge_values()) check(a);
  for (int i = 0; i < fx::test::kRandomCases; ++i) check(gen());
  SatCounter c;
  EXPECT_EQ(fx::neg(Fixed<24>::min(), c), Fixed<24>::max());
  EXPECT_EQ(fx::abs(Fixed<24>::min(), c), Fixed<24>::max());
  EXPECT_EQ(c.saturated, 2U);
  for (int i = 0; i < fx::test::kRandomCases; ++i) {
    const auto a = Fixed<8>::from_raw(gen());
    const auto b = Fixed<8>::from_raw(gen());
    ASSERT_EQ(fx::min(a, b).raw(), std::min(a.raw(), b.raw()));
    ASSERT_EQ(fx::max(a, b).raw(), std::max(a.raw(), b.raw()));
    ASSERT_EQ(a < b, a.raw() < b.raw());
    ASSERT_EQ(a <= b, a.raw() <= b.raw());
    ASSERT_EQ(a > b, a.raw() > b.raw());
    ASSERT_EQ(a >= b, a.raw() >= b.raw());
    ASSERT_EQ(a == b, a.raw() == b.raw());
    ASSERT_EQ(a != b, a.raw() != b.raw());
    const auto lo = fx::min(a, b);
    const auto hi = fx::max(a, b);
    const auto x = Fixed<8>::from_raw(gen());
    ASSERT_EQ(fx::clamp(x, lo, hi).raw(), std::clamp(x.raw(), lo.raw(), hi.raw()));
  }
}

TEST(FixedArith, MulAccRoundsOnceAndSaturatesItsPartialSums) {
  RawGenerator gen(0x3ACCU);
  for (int trial = 0; trial < 20000; ++trial) {
    fx::MulAcc<44> acc;
    SatCounter c;
    Int128 exact = 0;
    for (int k = 0; k < 6; ++k) {
      const std::int32_t a = gen() >> 2;  // partial sums stay below 2^63 (6 x 2^60)
      const std::int32_t b = gen();
      if (k % 2 == 0) {
        acc.add(Fixed<24>::from_raw(a), Fixed<20>::from_raw(b), c);
      } else {
        acc.add(Fixed<43>::from_raw(a), Fixed<1>::from_raw(b), c);  // another pair of formats, same Q44
      }
      exact += Int128{a} * b;
    }
    ASSERT_EQ(c.saturated, 0U);
    const Fixed<20> r = acc.result<20>(c);
    // reference: round(exact 2^-24), ties up (floor(exact 2^-24 + 1/2)), saturated
    const Expected want = fx::test::clamp_exact((exact + (Int128{1} << 23)) >> 24);
    ASSERT_EQ(r.raw(), want.raw) << trial;
    ASSERT_EQ(c.saturated, want.saturated ? 1U : 0U) << trial;
  }
  fx::MulAcc<0> big;
  SatCounter c;
  // 2^62 fits; the 2nd and 3rd add of 2^62 each overflow: held at 2^63 - 1, counted each
  for (int k = 0; k < 3; ++k) big.add(Fixed<0>::min(), Fixed<0>::min(), c);
  EXPECT_EQ(big.raw(), INT64_MAX);
  EXPECT_EQ(c.saturated, 2U);
  // six products of -2^62 + 2^31 from 2^63 - 1: the 5th and 6th adds leave int64, held at -2^63
  for (int k = 0; k < 6; ++k) big.add(Fixed<0>::min(), Fixed<0>::max(), c);
  EXPECT_EQ(big.raw(), INT64_MIN);
  EXPECT_EQ(c.saturated, 4U);
}

TEST(FixedArith, SatCounterStopsAtItsMaximumInsteadOfWrapping) {
  SatCounter c;
  c.saturated = UINT32_MAX - 1U;
  (void)fx::add(Fixed<0>::max(), Fixed<0>::lsb(), c);
  (void)fx::add(Fixed<0>::max(), Fixed<0>::lsb(), c);
  EXPECT_EQ(c.saturated, UINT32_MAX);
  c.div_by_zero = 5;
  EXPECT_EQ(c.total(), UINT32_MAX);
  EXPECT_FALSE(c.clean());
  c.reset();
  EXPECT_TRUE(c.clean());
}

// ---- the float boundary -----------------------------------------------------------

template <int F>
void check_from_double() {
  std::mt19937_64 rng(0xF10A7U + F);
  Stats st;
  auto check = [&](double x) {
    SatCounter c;
    const Fixed<F> y = fx::from_double<F>(x, c);
    const long double exact = std::ldexp(static_cast<long double>(x), F);
    st.record(0, 0, fx::test::round_saturate(exact), y.raw(), c, exact);
    EXPECT_EQ(c.nan_input, 0U);
  };
  const double lsb = std::ldexp(1.0, -F);
  for (double v : {0.0, -0.0, lsb, -lsb, 0.5 * lsb, -0.5 * lsb, 1.5 * lsb, -1.5 * lsb,
                   std::nextafter(0.5, 0.0) * lsb, -std::nextafter(0.5, 0.0) * lsb,
                   (2147483647.5 - 1.0 / 1024) * lsb, 2147483647.5 * lsb, -2147483648.5 * lsb,
                   (-2147483648.5 + 1.0 / 1024) * lsb, std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::max(),
                   std::numeric_limits<double>::denorm_min(), -std::numeric_limits<double>::denorm_min()}) {
    check(v);
  }
  for (int i = 0; i < fx::test::kRandomCases; ++i) {
    // random bit patterns: every exponent, every sign, including out of range
    double x = 0;
    const std::uint64_t bits = rng();
    static_assert(sizeof x == sizeof bits);
    __builtin_memcpy(&x, &bits, sizeof x);
    if (std::isnan(x)) continue;
    check(x);
    // and values within the range, on the LSB grid and between
    check(std::ldexp(static_cast<double>(static_cast<std::int64_t>(rng() >> 31)) - 4294967296.0, -F - 1));
  }
  char name[64];
  std::snprintf(name, sizeof name, "from_double Q%d", F);
  st.report(name);

  SatCounter c;
  EXPECT_EQ(fx::from_double<F>(std::nan(""), c).raw(), 0);
  EXPECT_EQ(fx::from_float<F>(std::nanf(""), c).raw(), 0);
  EXPECT_EQ(c.nan_input, 2U);
  EXPECT_EQ(c.saturated, 0U);
  // exact round trip of every format value through double
  RawGenerator gen(0x70D0U + F);
  for (int i = 0; i < fx::test::kRandomCases; ++i) {
    const auto v = Fixed<F>::from_raw(gen());
    ASSERT_EQ(fx::from_double<F>(fx::to_double(v), c), v);
    ASSERT_EQ(fx::to_float(v), static_cast<float>(std::ldexp(static_cast<long double>(v.raw()), -F)));
  }
  EXPECT_TRUE(c.saturated == 0U);
}

TEST(FixedArith, FromDoubleRoundsSaturatesAndFlagsNan) {
  check_from_double<0>();
  check_from_double<24>();
  check_from_double<31>();
  check_from_double<59>();
}

TEST(FixedArith, ConstexprEvaluation) {
  // the whole layer is usable in constant expressions (gains at compile time)
  constexpr auto kGain = [] {
    SatCounter c;
    return fx::mul(fx::from_double<24>(1.5, c), fx::from_double<24>(-2.25, c), c);
  }();
  static_assert(kGain.raw() == -(27 << 21));  // -3.375 = -27/8, times 2^24
  EXPECT_EQ(fx::to_double(kGain), -3.375);
}

// The step's compile-time round shifts (round_shift_c<D>, round_shift_product<D>)
// against the generic round_shift(x, D): the same int32 and the same count, for
// every int64 edge (0, +-1, the ties at +-2^(D-1), INT64_MIN/MAX and their
// neighbours, the sums that overflow the rounding add) and random values of every
// bit length.
template <int D>
void check_round_shift_c(std::uint64_t seed) {
  std::vector<std::int64_t> xs = {0, 1, -1, INT64_MAX, INT64_MAX - 1, INT64_MIN, INT64_MIN + 1,
                                  std::int64_t{1} << 62, -(std::int64_t{1} << 62)};
  for (int b = 0; b < 63; ++b) {
    const std::int64_t p = std::int64_t{1} << b;
    for (std::int64_t dlt = -2; dlt <= 2; ++dlt) {
      xs.push_back(p + dlt);
      xs.push_back(-p + dlt);
    }
  }
  if constexpr (D > 0 && D < 63) {
    const std::int64_t half = std::int64_t{1} << (D - 1);
    for (std::int64_t k : {0LL, 1LL, -1LL, 12345LL, -12345LL, 1LL << 30, -(1LL << 30), 1LL << 31, -(1LL << 31)}) {
      for (std::int64_t dlt = -1; dlt <= 1; ++dlt) {
        const Int128 t = Int128{k} * (Int128{1} << D) + half + dlt;  // around the ties
        if (t <= INT64_MAX && t >= INT64_MIN) xs.push_back(static_cast<std::int64_t>(t));
        const Int128 u = Int128{k} * (Int128{1} << D) - half + dlt;
        if (u <= INT64_MAX && u >= INT64_MIN) xs.push_back(static_cast<std::int64_t>(u));
      }
    }
    xs.push_back(INT64_MAX - half);       // the rounding add reaches INT64_MAX
    xs.push_back(INT64_MAX - half + 1);   // the add overflows: the generic form
  }
  std::mt19937_64 rng(seed);
  for (int i = 0; i < 200000; ++i) {
    const auto x = static_cast<std::int64_t>(rng());
    xs.push_back(x >> (i % 64));
  }
  long products = 0;
  for (const std::int64_t x : xs) {
    SatCounter want_c, got_c;
    const std::int32_t want = fx::detail::round_shift(x, D, want_c);
    ASSERT_EQ(fx::detail::round_shift_c<D>(x, got_c), want) << "D = " << D << ", x = " << x;
    ASSERT_EQ(got_c.saturated, want_c.saturated) << "D = " << D << ", x = " << x;
    if (x >= -(std::int64_t{1} << 62) && x <= (std::int64_t{1} << 62)) {  // the range of an int32 product
      SatCounter prod_c;
      ASSERT_EQ(fx::detail::round_shift_product<D>(x, prod_c), want) << "D = " << D << ", x = " << x;
      ASSERT_EQ(prod_c.saturated, want_c.saturated) << "D = " << D << ", x = " << x;
      ++products;
    }
  }
  EXPECT_GT(products, 100000);
}

TEST(FixedArith, CompileTimeRoundShiftEqualsTheGenericOne) {
  check_round_shift_c<-3>(1);
  check_round_shift_c<0>(2);
  check_round_shift_c<1>(3);
  check_round_shift_c<2>(4);
  check_round_shift_c<15>(5);
  check_round_shift_c<26>(6);
  check_round_shift_c<30>(7);
  check_round_shift_c<31>(8);
  check_round_shift_c<32>(9);  // the first shift with no range check
  check_round_shift_c<33>(10);
  check_round_shift_c<40>(11);
  check_round_shift_c<55>(12);
  check_round_shift_c<62>(13);
  check_round_shift_c<63>(14);
}

// detail::product (the step's 32 x 32 -> 64 product behind an optimisation barrier on
// the Cortex-M) is the exact product at run time and in constant evaluation.
TEST(FixedArith, ProductIsTheExactProduct) {
  static_assert(fx::detail::product(INT32_MIN, INT32_MIN) == (std::int64_t{1} << 62), "constexpr product");
  static_assert(fx::detail::product(INT32_MIN, INT32_MAX) == -(std::int64_t{1} << 62) + (std::int64_t{1} << 31),
                "constexpr product");
  const std::int32_t edges[] = {INT32_MIN, INT32_MIN + 1, -65536, -1, 0, 1, 65536, INT32_MAX - 1, INT32_MAX};
  for (const std::int32_t a : edges)
    for (const std::int32_t b : edges) ASSERT_EQ(fx::detail::product(a, b), std::int64_t{a} * b) << a << " " << b;
  std::mt19937_64 rng(0x5A11U);
  for (int i = 0; i < 100000; ++i) {
    const auto a = static_cast<std::int32_t>(rng());
    const auto b = static_cast<std::int32_t>(rng() >> (i % 32));
    ASSERT_EQ(fx::detail::product(a, b), std::int64_t{a} * b) << a << " " << b;
  }
}

// add_held (MulAcc, the drive's Acc) against the sum held within the int64 range
// [-2^63, 2^63 - 1] in 128 bits, with its count, at the edges and on random terms.
TEST(FixedArith, HeldSumEqualsTheClampedExactSum) {
  const std::int64_t kHeldMin = INT64_MIN;
  std::vector<std::int64_t> xs = {0, 1, -1, INT64_MAX, INT64_MAX - 1, kHeldMin, kHeldMin + 1, kHeldMin + 2, std::int64_t{1} << 62,
                                  -(std::int64_t{1} << 62)};
  std::mt19937_64 rng(0xADDU);
  for (int i = 0; i < 2000; ++i) xs.push_back(static_cast<std::int64_t>(rng()) >> (i % 64));
  for (const std::int64_t acc : xs) {
    for (const std::int64_t p : {std::int64_t{0}, std::int64_t{1}, std::int64_t{-1}, std::int64_t{1} << 62,
                                 -(std::int64_t{1} << 62), acc, acc == INT64_MIN ? INT64_MAX : -acc,
                                 static_cast<std::int64_t>(rng()) >> 1}) {
      const Int128 exact = Int128{acc} + p;
      const bool held = exact > INT64_MAX || exact < kHeldMin;
      const std::int64_t want = exact > INT64_MAX ? INT64_MAX : (exact < kHeldMin ? kHeldMin : static_cast<std::int64_t>(exact));
      SatCounter c;
      ASSERT_EQ(fx::detail::add_held(acc, p, c), want) << acc << " + " << p;
      ASSERT_EQ(c.saturated, held ? 1U : 0U) << acc << " + " << p;
    }
  }
}

// The SVPWM's reciprocal round(2^56 / v) without a 64-bit division, against
// udiv_round(2^56, v): both ends of the range, every power of two and its
// neighbours, both ends of every UDIV seed cell (vn 2^-16 constant), random v.
TEST(FixedArith, ReciprocalEqualsTheDivision) {
  long cases = 0;
  auto check = [&cases](std::uint32_t v) {
    if (v == 0U || v >= 0x80000000U) return;
    ++cases;
    ASSERT_EQ(fx::detail::recip_q56_round(v), fx::detail::udiv_round(std::uint64_t{1} << 56, v)) << v;
  };
  for (std::uint32_t v = 1; v < 4096; ++v) check(v);
  for (std::uint32_t v = 0x7FFFF000U; v < 0x80000000U; ++v) check(v);
  for (int b = 0; b < 31; ++b) {
    for (std::int64_t dlt = -3; dlt <= 3; ++dlt) check(static_cast<std::uint32_t>((std::int64_t{1} << b) + dlt));
  }
  for (int s = 1; s <= 6; ++s) {  // v = vn 2^-s, vn at both ends of each cell of 2^16
    for (std::uint32_t cell = 0x8000U; cell <= 0xFFFFU; ++cell) {
      check((cell << 16) >> s);
      check(((cell << 16) | 0xFFFFU) >> s);
    }
  }
  std::mt19937_64 rng(0x1D1CU);
  for (int i = 0; i < 1000000; ++i) check(static_cast<std::uint32_t>(rng() >> (33 + i % 8)));
  EXPECT_GT(cases, 1000000);
}
