#include "fuelpump/core/vsd.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fc = fuelpump::core;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
const double kAxes[6] = {0, 120, 240, 30, 150, 270};
}  // namespace

TEST(Vsd, BalancedSetMapsToDqAmplitudeWithNoXy) {
  const double amp = 23.0;
  const double th = 0.7;
  double ph[6];
  for (int k = 0; k < 6; ++k) ph[k] = amp * std::cos(th - kAxes[k] * kDeg);
  const fc::Vsd<double> v = fc::vsd_from_phases(ph);
  const fc::Dq<double> dq = fc::park(v.alpha, v.beta, fc::SinCos<double>{std::sin(th), std::cos(th)});
  EXPECT_NEAR(dq.d, amp, 1e-12);
  EXPECT_NEAR(dq.q, 0.0, 1e-12);
  EXPECT_NEAR(v.x, 0.0, 1e-12);
  EXPECT_NEAR(v.y, 0.0, 1e-12);
}

TEST(Vsd, PhasesRoundTrip) {
  const fc::Vsd<double> v{3.0, -4.0, 0.5, -0.25};
  double ph[6];
  fc::phases_from_vsd(v, ph);
  const fc::Vsd<double> back = fc::vsd_from_phases(ph);
  EXPECT_NEAR(back.alpha, v.alpha, 1e-12);
  EXPECT_NEAR(back.beta, v.beta, 1e-12);
  EXPECT_NEAR(back.x, v.x, 1e-12);
  EXPECT_NEAR(back.y, v.y, 1e-12);
  EXPECT_NEAR(ph[0] + ph[1] + ph[2], 0.0, 1e-12);  // isolated neutral of set 1
  EXPECT_NEAR(ph[3] + ph[4] + ph[5], 0.0, 1e-12);  // and of set 2
}

TEST(Vsd, ParkRoundTrip) {
  const fc::SinCos<double> sc{std::sin(2.1), std::cos(2.1)};
  double a = 0.0;
  double b = 0.0;
  fc::inverse_park(fc::Dq<double>{-7.0, 31.0}, sc, a, b);
  const fc::Dq<double> dq = fc::park(a, b, sc);
  EXPECT_NEAR(dq.d, -7.0, 1e-12);
  EXPECT_NEAR(dq.q, 31.0, 1e-12);
}

TEST(Vsd, SvpwmLinearUpToVdcOverSqrt3) {
  const double vdc = 270.0;
  for (double scale : {0.999, 1.05}) {
    const double amp = scale * vdc / std::sqrt(3.0);
    bool any_clamp = false;
    for (int i = 0; i < 360; ++i) {
      double ph[6];
      for (int k = 0; k < 6; ++k) ph[k] = amp * std::cos(i * kDeg - kAxes[k] * kDeg);
      double duty[6];
      any_clamp = fc::svpwm_duties(ph, vdc, duty) || any_clamp;
      for (double d : duty) {
        EXPECT_GE(d, 0.0);
        EXPECT_LE(d, 1.0);
      }
      if (scale < 1.0) {
        // the line-to-neutral voltage the set sees equals the demand
        const double mean1 = (duty[0] + duty[1] + duty[2]) / 3.0;
        EXPECT_NEAR(vdc * (duty[0] - mean1), ph[0], 1e-9);
      }
    }
    EXPECT_EQ(any_clamp, scale > 1.0) << scale;
  }
}
