// TIM4 encoder interface (stm32g4_encoder_config.hpp). RM0440 "TIM2/TIM3/TIM4/TIM5":
// encoder mode 3 (SMS = 0011), IC1/IC2 on TI1/TI2, index on ETR (TIMx_ECR.IE).
#include <gtest/gtest.h>

#include "stm32g4_encoder.hpp"
#include "stm32g4_encoder_config.hpp"

namespace g4 = fuelpump::targets::stm32g4;

TEST(Stm32g4Encoder, RegisterValues) {
  const g4::EncoderRegisters& r = g4::kEncoderConfig;
  EXPECT_EQ(r.smcr, 0x00000303u);   // SMS = 0011, ETF = 0011
  EXPECT_EQ(r.ccmr1, 0x00003131u);  // CC1S = 01, IC1F = 0011, CC2S = 01, IC2F = 0011
  EXPECT_EQ(r.ccer, 0u);
  EXPECT_EQ(r.arr, 4095u);          // 1024 lines x 4 - 1
  EXPECT_EQ(r.ecr, 0x00000001u);    // IE, IDIR = 00, FIDX = 0, IPOS = 00
  EXPECT_EQ(r.cr1, 0x00000001u);
  EXPECT_EQ(g4::kEncoderCountsPerTurn, 4096u);
}

TEST(Stm32g4Encoder, Angle) {
  constexpr float kPi = 3.14159265358979f;
  EXPECT_FLOAT_EQ(g4::encoder_angle_rad(0u, 4096u, 0.0f), 0.0f);
  EXPECT_FLOAT_EQ(g4::encoder_angle_rad(1024u, 4096u, 0.0f), 0.5f * kPi);
  EXPECT_FLOAT_EQ(g4::encoder_angle_rad(2048u, 4096u, 0.0f), kPi);
  EXPECT_NEAR(g4::encoder_angle_rad(4095u, 4096u, 0.0f), 2.0f * kPi * 4095.0f / 4096.0f, 1e-6);
  EXPECT_FLOAT_EQ(g4::encoder_angle_rad(4096u, 4096u, 0.0f), 0.0f);  // wraps
  EXPECT_NEAR(g4::encoder_angle_rad(0u, 4096u, -0.5f), 2.0f * kPi - 0.5f, 1e-6);
  EXPECT_NEAR(g4::encoder_angle_rad(3072u, 4096u, 1.0f), 1.5f * kPi + 1.0f, 1e-6);
  EXPECT_NEAR(g4::encoder_angle_rad(3072u, 4096u, 2.0f), 1.5f * kPi + 2.0f - 2.0f * kPi, 1e-6);
  EXPECT_FLOAT_EQ(g4::encoder_angle_rad(5u, 0u, 0.0f), 0.0f);
  for (std::uint32_t c = 0; c < 4096u; c += 7u) {
    const float a = g4::encoder_angle_rad(c, 4096u, 0.3f);
    EXPECT_GE(a, 0.0f);
    EXPECT_LT(a, 2.0f * kPi);
  }
}
