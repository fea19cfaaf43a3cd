#pragma once
// Shared by the fixed-point stage tests: a Fixed<F> as double, and a double
// quantised to Fixed<F> that the test expects to fit (no saturation counted).
#include <gtest/gtest.h>

#include "fuelpump/core/fixed/fixed.hpp"
#include "fuelpump/core/fixed/fixed_float.hpp"

namespace fuelpump::core::fixed::test {

template <int F>
double d(Fixed<F> x) {
  return to_double(x);
}

template <int F>
Fixed<F> q(double v) {
  SatCounter c;
  const Fixed<F> r = from_double<F>(v, c);
  EXPECT_TRUE(c.clean()) << v;
  return r;
}

}  // namespace fuelpump::core::fixed::test
