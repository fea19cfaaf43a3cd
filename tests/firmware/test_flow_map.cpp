#include "fuelpump/core/flow_map.hpp"

#include <gtest/gtest.h>

namespace fc = fuelpump::core;

namespace {
constexpr double kLpm = 1e-3 / 60.0;
constexpr double kRpm = 2.0 * 3.14159265358979323846 / 60.0;
}  // namespace

TEST(FlowMap, RatedPointNear6000Rpm) {
  fc::PumpModel<double> p;
  fc::FlowToSpeed<double> map(p);
  EXPECT_NEAR(map.speed_rad_s(56.0 * kLpm) / kRpm, 6000.0, 60.0);  // NOTES.md: about 6000 rpm
  EXPECT_NEAR(map.outlet_pressure_Pa(56.0 * kLpm, p), 8.0e6, 0.1e6);
}

TEST(FlowMap, PaperOperatingPoints) {
  fc::FlowToSpeed<double> map{fc::PumpModel<double>{}};
  EXPECT_NEAR(map.speed_rad_s(20.0 * kLpm) / kRpm, 2120.0, 30.0);  // NOTES.md
  EXPECT_NEAR(map.speed_rad_s(35.0 * kLpm) / kRpm, 3740.0, 40.0);
}

TEST(FlowMap, MonotonicThroughReversedLeakage) {
  fc::FlowToSpeed<double> map{fc::PumpModel<double>{}};
  double prev = map.speed_rad_s(0.0);
  for (int i = 1; i <= 700; ++i) {
    const double w = map.speed_rad_s(0.1 * i * kLpm);
    EXPECT_GT(w, prev) << i;
    prev = w;
  }
}

TEST(FlowMap, FloatAgreesWithDouble) {
  fc::FlowToSpeed<float> mf{fc::PumpModel<float>{}};
  fc::FlowToSpeed<double> md{fc::PumpModel<double>{}};
  for (double q : {10.0, 20.0, 35.0, 56.0}) {
    const double wd = md.speed_rad_s(q * kLpm);
    EXPECT_NEAR(static_cast<double>(mf.speed_rad_s(static_cast<float>(q * kLpm))), wd, 1e-5 * wd);
  }
}
