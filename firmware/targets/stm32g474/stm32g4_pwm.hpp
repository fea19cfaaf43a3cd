#pragma once
// Inverter PWM on TIM1 (set 1: a1 b1 c1) and TIM8 (set 2: a2 b2 c2), register level.
// The configuration is computed at compile time from stm32g4_board_config.hpp by the
// pure functions of stm32g4_pwm_config.hpp; this file only writes it.
//
// Safe state = MOE cleared on both timers: with OSSI = 1 every output is driven to its
// idle level (OISx = OISxN = 0, all twelve switches off). The hardware break (BKIN,
// active low) clears MOE without software; AOE = 0 keeps it cleared until software
// sets it again.
#include <cstdint>

#include "stm32g4_adc_config.hpp"
#include "stm32g4_board_config.hpp"
#include "stm32g4_driver_status.hpp"
#include "stm32g4_pwm_config.hpp"

namespace fuelpump::targets::stm32g4 {

// Timer ticks per ADC clock cycle, and the ADC trigger advance: the centre of the three
// current sampling windows (ranks 1..3 of each ADC, 6.5 cycles each) before the peak.
inline constexpr std::uint32_t kTimerTicksPerAdcCycle = board::kTimerClock_Hz / board::kAdcClock_Hz;
inline constexpr std::uint32_t kAdcTriggerAdvanceTicks =
    sampling_centre_ticks(adc::kSmp6_5, 3u, kTimerTicksPerAdcCycle);

inline constexpr PwmConfig kPwmConfig = make_pwm_config(
    {board::kTimerClock_Hz, board::kPwm_Hz, board::kDeadTime_ns, kAdcTriggerAdvanceTicks, board::kBreakFilterCode});
static_assert(kPwmConfig.ok, "PWM configuration out of range");
static_assert(kPwmConfig.tim1.arr == 4250u, "20 kHz centre-aligned at 170 MHz");
static_assert(kTimerTicksPerAdcCycle * board::kAdcClock_Hz == board::kTimerClock_Hz, "integer clock ratio");

// Duty limits: the low side must conduct (after dead time and settling) through the
// whole sampling window; the high side may be off for the whole period.
inline constexpr std::uint32_t kCcrMin = 0u;
inline constexpr std::uint32_t kCcrMax = max_ccr_for_sampling(
    kPwmConfig.tim1.arr, kAdcTriggerAdvanceTicks, kPwmConfig.dead_time.ticks,
    encode_dead_time(board::kShuntSettle_ns, board::kTimerClock_Hz).ticks);

// Clocks, registers, outputs configured and idle (MOE = 0), counters stopped. Call
// before the PWM pins are switched to their alternate function.
DriverStatus pwm_init();
// Starts TIM1 (TIM8 follows through its trigger input) and checks that the update event
// falls on the counter underflow (the counter counts up right after it).
DriverStatus pwm_start();

// MOE = 0 on both timers (safe state). Callable from any context, also before pwm_init
// (writes to an unclocked timer are ignored).
void pwm_force_outputs_off();
// At run time the fast loop writes CCR1..3 of TIM1 (a1 b1 c1) and TIM8 (a2 b2 c2) and
// MOE (AppBoard::apply, stm32g4_app_board.hpp).

}  // namespace fuelpump::targets::stm32g4
