#pragma once
// The fixed-point drive (fuelpump/core/fixed_drive.hpp, FixedDrive::step) as a PIL
// kernel: one record per current-loop step, every field a raw fixed-point integer in
// the drive's own formats (what an MCU without FPU feeds it from its ADC), so the step
// is integer only from the record in to the record out (INTEGER_STEP). The controller
// is fixed at build time (FUELPUMP_PIL_CONTROLLER: 0 pi, 1 smc, 2 pasmc); gains are the
// checked-in default design, the rest the defaults of DriveConfig, as fuelpump-sim
// --arith fixed runs them.
#include <cstdint>

#include "fuelpump/pil/drive_flags.hpp"

namespace fuelpump::pil::drive_fixed {

struct DriveFixedInput {
  std::int32_t i_phase_q24[6];        // A
  std::uint32_t theta_m_turns;        // mechanical angle, 2^32 per turn
  std::int32_t vdc_q20;               // V
  std::int32_t flowmeter_q40;         // m^3/s
  std::int32_t flow_at_horizon_q40;   // the engine controller's demand at t + l_y
  std::int32_t start_flow_q40;        // read on the first record only (steady start)
  std::uint32_t enable;
};
static_assert(sizeof(DriveFixedInput) == 48, "record layout is part of the trace format");

// flags: fuelpump/pil/drive_flags.hpp

struct DriveFixedOutput {
  std::int32_t duty_q30[6];
  std::int32_t ud_q20, uq_q20;
  std::int32_t u_demand_q20;
  std::int32_t id_ref_q24;
  std::int32_t omega_est_q20;
  std::int32_t accel_est_q15;
  std::uint32_t flags;
  std::uint32_t arithmetic_events;  // FixedDriveCounters::total() (saturated at 2^32 - 1)
};
static_assert(sizeof(DriveFixedOutput) == 56, "record layout is part of the trace format");

inline constexpr char kDriveFixedOutputFormat[] = "<12i2I";

}  // namespace fuelpump::pil::drive_fixed
