#include "fuelpump/core/scalar_math.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

namespace fc = fuelpump::core;

TEST(ScalarMath, SinCosMatchesLibmToFloatPrecision) {
  float worst = 0.0f;
  for (int i = -20000; i <= 20000; ++i) {
    const float x = static_cast<float>(i) * 0.00157f;  // about +-31 rad
    const fc::SinCos<float> sc = fc::sin_cos(x);
    worst = std::fmax(worst, std::fabs(sc.s - static_cast<float>(std::sin(static_cast<double>(x)))));
    worst = std::fmax(worst, std::fabs(sc.c - static_cast<float>(std::cos(static_cast<double>(x)))));
  }
  EXPECT_LT(worst, 1.0e-6f);
}

TEST(ScalarMath, WrapKeepsAngleInRange) {
  for (int i = -1000; i <= 1000; ++i) {
    const float x = static_cast<float>(i) * 0.0731f;
    const float w = fc::wrap_two_pi(x);
    EXPECT_GE(w, 0.0f);
    EXPECT_LT(w, fc::Const<float>::two_pi);
    const float p = fc::wrap_pi(x);
    EXPECT_GE(p, -fc::Const<float>::pi);
    EXPECT_LT(p, fc::Const<float>::pi);
  }
}

TEST(ScalarMath, ExpOfMatchesLibm) {
  for (double x : {-5.0, -1.0, -0.05, -1e-3, 0.0, 0.3, 2.0}) {
    EXPECT_NEAR(fc::exp_of(x), std::exp(x), 1e-12 * std::exp(x)) << x;
  }
}

TEST(ScalarMath, LimitDqKeepsDaxisAndCutsQ) {
  float ud = -80.0f;
  float uq = 140.0f;
  EXPECT_TRUE(fc::limit_dq(ud, uq, 150.0f));
  EXPECT_FLOAT_EQ(ud, -80.0f);
  EXPECT_NEAR(std::sqrt(ud * ud + uq * uq), 150.0f, 1e-3f);
  float a = 10.0f;
  float b = 20.0f;
  EXPECT_FALSE(fc::limit_dq(a, b, 150.0f));
  EXPECT_EQ(a, 10.0f);
  EXPECT_EQ(b, 20.0f);
}

// A float-to-int conversion out of range is undefined behaviour (UBSan found it
// reached from the observer and the drive with a 1e12 rad angle): saturate, and
// NaN gives 0, so the wraps stay finite whatever comes in.
TEST(ScalarMath, RoundToIntSaturatesAndMapsNanToZero) {
  EXPECT_EQ(fc::round_to_int(1e12F), INT32_MAX);
  EXPECT_EQ(fc::round_to_int(-1e12F), INT32_MIN);
  EXPECT_EQ(fc::round_to_int(std::numeric_limits<float>::infinity()), INT32_MAX);
  EXPECT_EQ(fc::round_to_int(std::numeric_limits<float>::quiet_NaN()), 0);
  EXPECT_EQ(fc::round_to_int(2.5F), 3);
  EXPECT_EQ(fc::round_to_int(-2.5F), -3);
  EXPECT_EQ(fc::round_to_int(2147483520.0F), 2147483520);
  EXPECT_EQ(fc::round_to_int(2147483646.6), INT32_MAX);
  const float w = fc::wrap_two_pi(1e12F);
  EXPECT_TRUE(w == w);
}
