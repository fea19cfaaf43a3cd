// Arming, fault and watchdog decisions of the fast loop (stm32g4_supervisor.hpp).
#include <gtest/gtest.h>

#include <limits>

#include "stm32g4_supervisor.hpp"

namespace g4 = fuelpump::targets::stm32g4;

namespace {
constexpr g4::SupervisorLimits kLimits{1000u, 200.0f, 330.0f};
constexpr g4::SupervisorInputs kAllGood{true, true, 0u, true, true, 270.0f, g4::kFaultNone};
}  // namespace

TEST(Stm32g4Supervisor, RunsOnlyWhenEverythingHolds) {
  EXPECT_TRUE(g4::run_allowed(kAllGood, kLimits));
  g4::SupervisorInputs in = kAllGood;
  in.command_valid = false;  // the state until hal/protocol's decoder is wired
  EXPECT_FALSE(g4::run_allowed(in, kLimits));
  in = kAllGood;
  in.command_enable = false;
  EXPECT_FALSE(g4::run_allowed(in, kLimits));
  in = kAllGood;
  in.command_age_periods = 1001u;
  EXPECT_FALSE(g4::run_allowed(in, kLimits));
  in.command_age_periods = 1000u;
  EXPECT_TRUE(g4::run_allowed(in, kLimits));
  in = kAllGood;
  in.offsets_ready = false;
  EXPECT_FALSE(g4::run_allowed(in, kLimits));
  in = kAllGood;
  in.angle_valid = false;
  EXPECT_FALSE(g4::run_allowed(in, kLimits));
  in = kAllGood;
  in.vdc_V = 199.0f;
  EXPECT_FALSE(g4::run_allowed(in, kLimits));
  in.vdc_V = 331.0f;
  EXPECT_FALSE(g4::run_allowed(in, kLimits));
  in.vdc_V = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(g4::run_allowed(in, kLimits));
  in = kAllGood;
  in.faults = g4::kFaultBreakTim8;
  EXPECT_FALSE(g4::run_allowed(in, kLimits));
}

TEST(Stm32g4Supervisor, SampleFaults) {
  const float ok[6] = {10.0f, -20.0f, 10.0f, 0.0f, 74.9f, -74.9f};
  EXPECT_EQ(g4::sample_faults(ok, 270.0f, 75.0f, 330.0f), g4::kFaultNone);
  const float high[6] = {10.0f, -20.0f, 10.0f, 0.0f, 75.1f, 0.0f};
  EXPECT_EQ(g4::sample_faults(high, 270.0f, 75.0f, 330.0f), g4::kFaultSoftwareOvercurrent);
  const float low[6] = {0.0f, 0.0f, -80.0f, 0.0f, 0.0f, 0.0f};
  EXPECT_EQ(g4::sample_faults(low, 270.0f, 75.0f, 330.0f), g4::kFaultSoftwareOvercurrent);
  const float nan[6] = {0.0f, std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f, 0.0f, 0.0f};
  EXPECT_EQ(g4::sample_faults(nan, 270.0f, 75.0f, 330.0f), g4::kFaultSoftwareOvercurrent);
  EXPECT_EQ(g4::sample_faults(ok, 331.0f, 75.0f, 330.0f), g4::kFaultOvervoltage);
  EXPECT_EQ(g4::sample_faults(ok, std::numeric_limits<float>::quiet_NaN(), 75.0f, 330.0f), g4::kFaultOvervoltage);
}

TEST(Stm32g4Supervisor, WatchdogRefresh) {
  EXPECT_TRUE(g4::watchdog_refresh_allowed(false, 0u, 200u));
  EXPECT_TRUE(g4::watchdog_refresh_allowed(false, 200u, 200u));
  EXPECT_FALSE(g4::watchdog_refresh_allowed(false, 201u, 200u));  // main loop stalled
  EXPECT_FALSE(g4::watchdog_refresh_allowed(true, 0u, 200u));     // overrun this period
}
