#pragma once
// Physical parameters of the pump controller board as this firmware assumes them. There
// is no board yet: every value here is a stated design assumption, to be replaced by the
// schematic's values (firmware/targets/README.md, "not run on hardware").
#include <cstdint>

namespace fuelpump::targets::stm32g4::board {

// Clocks (stm32g4_clock.hpp): SYSCLK = HCLK = PCLK1 = PCLK2 = 170 MHz; with APB /1 the
// timer kernel clocks equal PCLK (RM0440 "Timer clock": x1 when the APB prescaler is 1).
inline constexpr std::uint32_t kTimerClock_Hz = 170'000'000u;
inline constexpr std::uint32_t kFdcanKernelClock_Hz = 170'000'000u;  // PCLK1 (CCIPR.FDCANSEL = 10)
inline constexpr std::uint32_t kAdcClockDivider = 4u;                // ADC12_CCR.CKMODE = HCLK/4
inline constexpr std::uint32_t kAdcClock_Hz = 170'000'000u / kAdcClockDivider;  // 42.5 MHz
inline constexpr std::uint32_t kLsi_Hz = 32'000u;                    // IWDG clock, nominal

// Inverter: two three-phase bridges (set 1 on TIM1, set 2 on TIM8), 270 V bus.
inline constexpr std::uint32_t kPwm_Hz = 20'000u;
inline constexpr std::uint32_t kDeadTime_ns = 500u;        // gate driver + switch, assumed
inline constexpr std::uint32_t kShuntSettle_ns = 500u;     // ringing after the low side turns on
inline constexpr std::uint32_t kBreakFilterCode = 0x3u;    // BKF = fCK_INT, N = 8 (47 ns)

// Phase current sensing: one low-side shunt per leg, a bidirectional amplifier biased
// at VREF/2 (so 0 A reads 2048), inverting as seen from the phase (positive phase
// current, out of the inverter into the motor, gives a lower reading).
inline constexpr float kAdcVref_V = 3.3f;
inline constexpr std::uint32_t kAdcBits = 12u;
inline constexpr float kShunt_Ohm = 0.001f;
// Gain 10 -> +-165 A full scale: the range must contain the application's overcurrent
// trip (SensorLimits::overcurrent_trip_A, 90 A) with margin, or a saturated reading
// could never trip it (static_assert in stm32g4_app_board.cpp).
inline constexpr float kCurrentAmpGain = 10.0f;
inline constexpr bool kCurrentAmpInverting = true;

// Bus voltage divider: 1.2 MOhm over 10 kOhm (399 V full scale).
inline constexpr float kVbusDividerTop_Ohm = 1'200'000.0f;
inline constexpr float kVbusDividerBottom_Ohm = 10'000.0f;

// Rotor position: incremental encoder A/B/Z, 1024 lines (4096 counts per turn in x4).
// The alternative is a resolver with a resolver-to-digital converter on SPI (later).
inline constexpr std::uint32_t kEncoderLines = 1024u;
inline constexpr float kEncoderIndexOffset_rad = 0.0f;    // mechanical angle of the index vs d axis: calibrate
inline constexpr std::uint32_t kEncoderFilterCode = 0x3u;  // ICxF / ETF = fCK_INT, N = 8
// Until the first index pulse the count is relative to the power-up position, not to
// the rotor's d axis: the board reports a sensor fault (kFaultSensorInvalid, latched by
// the application until DriveControl.fault_reset) so the drive does not start on an
// unknown angle. An absolute sensor or an alignment routine would remove this.
inline constexpr bool kEncoderIndexRequired = true;

// Supervision. The drive's limits (bus voltage, overcurrent, overspeed, command
// timeouts) are the application's, the same on every board (firmware/app,
// sensor_check.hpp SensorLimits); only what is this board's own is here.
inline constexpr std::uint32_t kIwdgTimeout_us = 2'000u;   // 40 PWM periods
inline constexpr std::uint32_t kOffsetCalibrationSamples = 1'024u;  // 51.2 ms with PWM off
inline constexpr std::uint32_t kMainLoopStall_periods = 200u;       // 10 ms without a main-loop pass

}  // namespace fuelpump::targets::stm32g4::board
