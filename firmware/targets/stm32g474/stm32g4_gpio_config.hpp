#pragma once
// Pin assignment of the pump controller and the GPIO register values it needs (pure,
// host-tested). Alternate-function numbers from the STM32G474 datasheet (DS12288,
// "Alternate function" tables), cross-checked against ST's pin database as published in
// Zephyr's hal_stm32 pinctrl for the STM32G474RxTx (LQFP64). RM0440 "GPIO registers".
//
//   set 1, TIM1   CH1 PA8 AF6, CH2 PA9 AF6, CH3 PA10 AF6,
//                 CH1N PB13 AF6, CH2N PB14 AF6, CH3N PB15 AF4, BKIN PB12 AF6
//   set 2, TIM8   CH1 PC6 AF4, CH2 PC7 AF4, CH3 PC8 AF4,
//                 CH1N PC10 AF4, CH2N PC11 AF4, CH3N PC12 AF4, BKIN PD2 AF4
//   FDCAN1        RX PA11 AF9, TX PA12 AF9
//   encoder TIM4  CH1 (A) PB6 AF2, CH2 (B) PB7 AF2, ETR (Z, index) PB3 AF2
//   ADC1          IN1 PA0 i_a1, IN2 PA1 i_b1, IN3 PA2 i_c1, IN4 PA3 vbus
//   ADC2          IN3 PA6 i_a2, IN4 PA7 i_b2, IN5 PC4 i_c2
//   SWD           PA13, PA14 left as reset (PB3 = SWO is taken by the index: no SWO trace)
#include <cstdint>

#include "stm32g4_registers.hpp"

namespace fuelpump::targets::stm32g4 {

enum class Port : std::uint32_t { kA = 0u, kB = 1u, kC = 2u, kD = 3u };
enum class PinMode : std::uint32_t { kInput = 0u, kOutput = 1u, kAlternate = 2u, kAnalog = 3u };
enum class Pull : std::uint32_t { kNone = 0u, kUp = 1u, kDown = 2u };
enum class Speed : std::uint32_t { kLow = 0u, kMedium = 1u, kHigh = 2u, kVeryHigh = 3u };

struct Pin {
  Port port;
  std::uint32_t number;  // 0..15
  PinMode mode;
  std::uint32_t af;      // 0..15, for kAlternate
  Pull pull;
  Speed speed;
};

// Masked register values for one port: apply as reg = (reg & ~mask) | value.
struct PortSetup {
  std::uint32_t moder_mask, moder;
  std::uint32_t ospeedr_mask, ospeedr;
  std::uint32_t pupdr_mask, pupdr;
  std::uint32_t otyper_mask, otyper;  // all push-pull
  std::uint32_t afrl_mask, afrl;
  std::uint32_t afrh_mask, afrh;
};

constexpr PortSetup port_setup(const Pin* pins, std::uint32_t count, Port port) {
  PortSetup s{};
  for (std::uint32_t i = 0; i < count; ++i) {
    const Pin& p = pins[i];
    if (p.port != port) continue;
    const std::uint32_t two = 2u * p.number;
    s.moder_mask |= 0x3u << two;
    s.moder |= static_cast<std::uint32_t>(p.mode) << two;
    s.ospeedr_mask |= 0x3u << two;
    s.ospeedr |= static_cast<std::uint32_t>(p.speed) << two;
    s.pupdr_mask |= 0x3u << two;
    s.pupdr |= static_cast<std::uint32_t>(p.pull) << two;
    s.otyper_mask |= 1u << p.number;
    if (p.mode == PinMode::kAlternate) {
      const std::uint32_t four = 4u * (p.number % 8u);
      if (p.number < 8u) {
        s.afrl_mask |= 0xFu << four;
        s.afrl |= (p.af & 0xFu) << four;
      } else {
        s.afrh_mask |= 0xFu << four;
        s.afrh |= (p.af & 0xFu) << four;
      }
    }
  }
  return s;
}

template <std::uint32_t N>
constexpr PortSetup port_setup(const Pin (&pins)[N], Port port) {
  return port_setup(pins, N, port);
}

// The twelve gate-driver outputs. A pull-down keeps each gate input low while the pin
// is not yet driven; the board must have its own pull-downs too (reset state: analog).
inline constexpr Pin kPwmPins[] = {
    {Port::kA, 8u, PinMode::kAlternate, 6u, Pull::kDown, Speed::kHigh},   // TIM1_CH1  a1 high
    {Port::kA, 9u, PinMode::kAlternate, 6u, Pull::kDown, Speed::kHigh},   // TIM1_CH2  b1 high
    {Port::kA, 10u, PinMode::kAlternate, 6u, Pull::kDown, Speed::kHigh},  // TIM1_CH3  c1 high
    {Port::kB, 13u, PinMode::kAlternate, 6u, Pull::kDown, Speed::kHigh},  // TIM1_CH1N a1 low
    {Port::kB, 14u, PinMode::kAlternate, 6u, Pull::kDown, Speed::kHigh},  // TIM1_CH2N b1 low
    {Port::kB, 15u, PinMode::kAlternate, 4u, Pull::kDown, Speed::kHigh},  // TIM1_CH3N c1 low
    {Port::kC, 6u, PinMode::kAlternate, 4u, Pull::kDown, Speed::kHigh},   // TIM8_CH1  a2 high
    {Port::kC, 7u, PinMode::kAlternate, 4u, Pull::kDown, Speed::kHigh},   // TIM8_CH2  b2 high
    {Port::kC, 8u, PinMode::kAlternate, 4u, Pull::kDown, Speed::kHigh},   // TIM8_CH3  c2 high
    {Port::kC, 10u, PinMode::kAlternate, 4u, Pull::kDown, Speed::kHigh},  // TIM8_CH1N a2 low
    {Port::kC, 11u, PinMode::kAlternate, 4u, Pull::kDown, Speed::kHigh},  // TIM8_CH2N b2 low
    {Port::kC, 12u, PinMode::kAlternate, 4u, Pull::kDown, Speed::kHigh},  // TIM8_CH3N c2 low
};

// Everything else: break inputs (pull-up: the comparator output is open drain, active
// low), CAN, encoder, analog inputs.
inline constexpr Pin kOtherPins[] = {
    {Port::kB, 12u, PinMode::kAlternate, 6u, Pull::kUp, Speed::kLow},     // TIM1_BKIN
    {Port::kD, 2u, PinMode::kAlternate, 4u, Pull::kUp, Speed::kLow},      // TIM8_BKIN
    {Port::kA, 11u, PinMode::kAlternate, 9u, Pull::kNone, Speed::kHigh},  // FDCAN1_RX
    {Port::kA, 12u, PinMode::kAlternate, 9u, Pull::kNone, Speed::kHigh},  // FDCAN1_TX
    {Port::kB, 6u, PinMode::kAlternate, 2u, Pull::kUp, Speed::kLow},      // TIM4_CH1 encoder A
    {Port::kB, 7u, PinMode::kAlternate, 2u, Pull::kUp, Speed::kLow},      // TIM4_CH2 encoder B
    {Port::kB, 3u, PinMode::kAlternate, 2u, Pull::kUp, Speed::kLow},      // TIM4_ETR encoder Z
    {Port::kA, 0u, PinMode::kAnalog, 0u, Pull::kNone, Speed::kLow},       // ADC1_IN1 i_a1
    {Port::kA, 1u, PinMode::kAnalog, 0u, Pull::kNone, Speed::kLow},       // ADC1_IN2 i_b1
    {Port::kA, 2u, PinMode::kAnalog, 0u, Pull::kNone, Speed::kLow},       // ADC1_IN3 i_c1
    {Port::kA, 3u, PinMode::kAnalog, 0u, Pull::kNone, Speed::kLow},       // ADC1_IN4 vbus
    {Port::kA, 6u, PinMode::kAnalog, 0u, Pull::kNone, Speed::kLow},       // ADC2_IN3 i_a2
    {Port::kA, 7u, PinMode::kAnalog, 0u, Pull::kNone, Speed::kLow},       // ADC2_IN4 i_b2
    {Port::kC, 4u, PinMode::kAnalog, 0u, Pull::kNone, Speed::kLow},       // ADC2_IN5 i_c2
};

inline constexpr std::uint32_t kPortCount = 4u;  // A..D

}  // namespace fuelpump::targets::stm32g4
