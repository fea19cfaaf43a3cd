// IWDG prescaler and reload (stm32g4_iwdg_config.hpp). RM0440 "IWDG":
// timeout = (RL + 1) x 4 x 2^PR / f_LSI, LSI 32 kHz nominal.
#include <gtest/gtest.h>

#include "stm32g4_iwdg.hpp"
#include "stm32g4_iwdg_config.hpp"

namespace g4 = fuelpump::targets::stm32g4;

TEST(Stm32g4Iwdg, StatedTimeoutTwoMilliseconds) {
  // /4: one count = 125 us; 2 ms = 16 counts -> PR = 0, RL = 15.
  EXPECT_TRUE(g4::kIwdgConfig.ok);
  EXPECT_EQ(g4::kIwdgConfig.pr, 0u);
  EXPECT_EQ(g4::kIwdgConfig.rlr, 15u);
  EXPECT_EQ(g4::kIwdgConfig.timeout_us, 2000u);
}

TEST(Stm32g4Iwdg, OtherTimeouts) {
  // 1 s: /4 would need 8000 counts (> 4096); /8: 4000 counts -> PR = 1, RL = 3999.
  const g4::IwdgConfig one_second = g4::iwdg_config(1'000'000u, 32'000u);
  ASSERT_TRUE(one_second.ok);
  EXPECT_EQ(one_second.pr, 1u);
  EXPECT_EQ(one_second.rlr, 3999u);
  EXPECT_EQ(one_second.timeout_us, 1'000'000u);
  // The longest: /256, RL = 0xFFF = 32.768 s.
  const g4::IwdgConfig longest = g4::iwdg_config(32'768'000u, 32'000u);
  ASSERT_TRUE(longest.ok);
  EXPECT_EQ(longest.pr, 6u);
  EXPECT_EQ(longest.rlr, 0xFFFu);
  // The shortest: /4, RL = 0 = 125 us.
  const g4::IwdgConfig shortest = g4::iwdg_config(125u, 32'000u);
  ASSERT_TRUE(shortest.ok);
  EXPECT_EQ(shortest.pr, 0u);
  EXPECT_EQ(shortest.rlr, 0u);
  // 10 ms: /4, 80 counts.
  EXPECT_EQ(g4::iwdg_config(10'000u, 32'000u).rlr, 79u);
}

TEST(Stm32g4Iwdg, OutOfRange) {
  EXPECT_FALSE(g4::iwdg_config(40'000'000u, 32'000u).ok);  // > 32.768 s
  EXPECT_FALSE(g4::iwdg_config(50u, 32'000u).ok);          // < half a count
  EXPECT_FALSE(g4::iwdg_config(0u, 32'000u).ok);
}
