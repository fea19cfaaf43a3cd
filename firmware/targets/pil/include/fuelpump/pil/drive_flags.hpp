#pragma once
// The flags word of the drive kernels' output records (drive, drive_fixed,
// arith_drive_fixed, open_phase): one meaning of each bit for all four, so the
// trace comparisons (tools/pil) read them alike. The application kernel (app/) has
// flags of its own.
#include <cstdint>

namespace fuelpump::pil {

inline constexpr std::uint32_t kFlagVoltageLimited = 1U << 0;  // the voltage limit acted
inline constexpr std::uint32_t kFlagDutyClamped = 1U << 1;     // a duty was clamped to [0, 1]
inline constexpr std::uint32_t kFlagSlowTick = 1U << 2;        // the drive ran its slow loop
inline constexpr std::uint32_t kFlagEnabled = 1U << 3;         // the output enabled the PWM

// The word from a drive telemetry (float DriveTelemetry or FixedDriveTelemetry: both
// carry voltage_limited, duty_clamped, slow_tick) and the output's enable.
template <typename Telemetry>
constexpr std::uint32_t drive_flags(const Telemetry& t, bool enabled) {
  return (t.voltage_limited ? kFlagVoltageLimited : 0U) | (t.duty_clamped ? kFlagDutyClamped : 0U) |
         (t.slow_tick ? kFlagSlowTick : 0U) | (enabled ? kFlagEnabled : 0U);
}

}  // namespace fuelpump::pil
