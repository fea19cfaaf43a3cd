// How the target configures and starts the control core (stm32g4_drive_setup.hpp), and
// a few host steps of Drive<float> with that configuration.
#include <gtest/gtest.h>

#include <cmath>

#include "fuelpump/core/drive.hpp"
#include "stm32g4_drive_setup.hpp"
#include "stm32g4_pwm.hpp"

namespace g4 = fuelpump::targets::stm32g4;
namespace fc = fuelpump::core;

TEST(Stm32g4DriveSetup, ConfigMatchesTheTimers) {
  const fc::DriveConfig<float> cfg = g4::make_drive_config();
  // 2 ARR / f_timer = 8500 / 170 MHz = 50 us.
  EXPECT_FLOAT_EQ(cfg.pwm_period_s, 2.0f * static_cast<float>(g4::kPwmConfig.tim1.arr) / 170.0e6f);
  EXPECT_EQ(cfg.slow_divider, 10u);
  EXPECT_FLOAT_EQ(cfg.slow_period_s(), cfg.preview.slow_period_s);
  EXPECT_EQ(cfg.preview.preview_steps, fc::generated::kPreviewGainsDefault.preview_steps);
  EXPECT_EQ(cfg.preview.Fe[0][0], fc::generated::kPreviewGainsDefault.Fe[0][0]);
  EXPECT_EQ(cfg.controller, fc::ControllerKind::kPasmc);
}

TEST(Stm32g4DriveSetup, StandstillFlowGivesZeroSpeed) {
  const fc::PumpModel<float> pump{};
  const float q0 = g4::standstill_flow_m3_s(pump);
  const fc::FlowToSpeed<float> map(pump);
  EXPECT_GT(q0, 0.0f);
  EXPECT_LT(q0, 1.0e-4f);  // below 6 L/min
  EXPECT_LT(map.speed_rad_s(0.0f), 0.0f);
  EXPECT_NEAR(map.speed_rad_s(q0), 0.0f, 1.0e-3f);
}

TEST(Stm32g4DriveSetup, DisabledStepsGiveHalfDuty) {
  fc::Drive<float> drive;
  drive.configure(g4::make_drive_config());
  fc::SensorInputs<float> s{};
  s.vdc_V = 270.0f;
  drive.reset_steady(g4::standstill_flow_m3_s(drive.config().pump), s);
  for (int k = 0; k < 40; ++k) {
    fc::DriveOutput<float> out{};
    drive.step(s, fc::DriveCommand<float>{0.0f, false}, out);
    EXPECT_FALSE(out.enable);
    for (float d : out.duty) {
      EXPECT_TRUE(std::isfinite(d));
      EXPECT_FLOAT_EQ(d, 0.5f);
      const g4::Ccr c = g4::duty_to_ccr(d, g4::kPwmConfig.tim1.arr, g4::kCcrMin, g4::kCcrMax);
      EXPECT_EQ(c.value, 2125u);
    }
    EXPECT_EQ(drive.telemetry().slow_tick, k % 10 == 9);
  }
}
