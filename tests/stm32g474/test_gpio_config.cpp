// Pin assignment and the GPIO register values it gives (stm32g4_gpio_config.hpp).
// RM0440 "GPIO registers": MODER/OSPEEDR/PUPDR 2 bits per pin, AFRL pins 0..7 and
// AFRH pins 8..15 4 bits per pin.
#include <gtest/gtest.h>

#include "stm32g4_gpio_config.hpp"

namespace g4 = fuelpump::targets::stm32g4;

TEST(Stm32g4Gpio, Tim1HighSidesOnPortA) {
  const g4::PortSetup a = g4::port_setup(g4::kPwmPins, g4::Port::kA);
  EXPECT_EQ(a.moder_mask, 0x003F0000u);   // pins 8, 9, 10
  EXPECT_EQ(a.moder, 0x002A0000u);        // 10 = alternate function
  EXPECT_EQ(a.afrh_mask, 0x00000FFFu);
  EXPECT_EQ(a.afrh, 0x00000666u);         // AF6 = TIM1_CH1..CH3
  EXPECT_EQ(a.afrl_mask, 0u);
  EXPECT_EQ(a.pupdr, 0x002A0000u);        // pull-down
  EXPECT_EQ(a.ospeedr, 0x002A0000u);      // high speed
  EXPECT_EQ(a.otyper_mask, 0x00000700u);
  EXPECT_EQ(a.otyper, 0u);                // push-pull
}

TEST(Stm32g4Gpio, Tim1LowSidesOnPortB) {
  const g4::PortSetup b = g4::port_setup(g4::kPwmPins, g4::Port::kB);
  EXPECT_EQ(b.moder_mask, 0xFC000000u);   // pins 13, 14, 15
  EXPECT_EQ(b.moder, 0xA8000000u);
  EXPECT_EQ(b.afrh_mask, 0xFFF00000u);
  EXPECT_EQ(b.afrh, 0x46600000u);         // PB13 AF6, PB14 AF6, PB15 AF4 (TIM1_CH3N)
}

TEST(Stm32g4Gpio, Tim8OnPortC) {
  const g4::PortSetup c = g4::port_setup(g4::kPwmPins, g4::Port::kC);
  EXPECT_EQ(c.afrl_mask, 0xFF000000u);    // PC6, PC7
  EXPECT_EQ(c.afrl, 0x44000000u);
  EXPECT_EQ(c.afrh_mask, 0x000FFF0Fu);    // PC8, PC10, PC11, PC12
  EXPECT_EQ(c.afrh, 0x00044404u);
  EXPECT_EQ(c.moder, 0x02A2A000u);        // 6, 7, 8, 10, 11, 12 alternate
}

TEST(Stm32g4Gpio, CanEncoderBreakAndAnalog) {
  const g4::PortSetup a = g4::port_setup(g4::kOtherPins, g4::Port::kA);
  EXPECT_EQ(a.afrh_mask, 0x000FF000u);    // PA11, PA12
  EXPECT_EQ(a.afrh, 0x00099000u);         // AF9 = FDCAN1
  // PA0..PA3, PA6, PA7 analog (11), PA11/PA12 alternate (10).
  EXPECT_EQ(a.moder, 0x0280F0FFu);
  const g4::PortSetup b = g4::port_setup(g4::kOtherPins, g4::Port::kB);
  EXPECT_EQ(b.afrl_mask, 0xFF00F000u);    // PB3, PB6, PB7
  EXPECT_EQ(b.afrl, 0x22002000u);         // AF2 = TIM4 ETR, CH1, CH2
  EXPECT_EQ(b.afrh_mask, 0x000F0000u);    // PB12
  EXPECT_EQ(b.afrh, 0x00060000u);         // AF6 = TIM1_BKIN
  const g4::PortSetup d = g4::port_setup(g4::kOtherPins, g4::Port::kD);
  EXPECT_EQ(d.afrl, 0x00000400u);         // PD2 AF4 = TIM8_BKIN
  EXPECT_EQ(d.pupdr, 0x00000010u);        // pull-up
}

TEST(Stm32g4Gpio, NoPinIsUsedTwice) {
  std::uint32_t used[g4::kPortCount] = {};
  const auto claim = [&used](const g4::Pin& p) {
    const std::uint32_t bit = 1u << p.number;
    const auto port = static_cast<std::uint32_t>(p.port);
    EXPECT_EQ(used[port] & bit, 0u) << "port " << port << " pin " << p.number;
    used[port] |= bit;
  };
  for (const g4::Pin& p : g4::kPwmPins) claim(p);
  for (const g4::Pin& p : g4::kOtherPins) claim(p);
  // SWD (PA13 SWDIO, PA14 SWCLK) stays free.
  EXPECT_EQ(used[0] & ((1u << 13) | (1u << 14)), 0u);
}
