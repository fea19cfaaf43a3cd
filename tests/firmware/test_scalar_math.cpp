#include "fuelpump/core/scalar_math.hpp"

#include <gtest/gtest.h>

#include <cmath>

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
